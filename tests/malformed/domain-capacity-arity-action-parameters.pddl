; capacity: an action with 9 parameters, more than MAX_ARITY (8)
; expect: 8:57: error: capacity exceeded: MAX_ARITY = 8 (every profile; raise it in core/src/limits.rs), found '?w8'
(define (domain rover)
  (:requirements :strips :typing)
  (:types rover waypoint)
  (:predicates (rover_at ?r - rover ?w - waypoint))
  (:action survey
    :parameters (?r - rover ?w1 ?w2 ?w3 ?w4 ?w5 ?w6 ?w7 ?w8 - waypoint)
    :precondition (rover_at ?r ?w1)
    :effect (and (not (rover_at ?r ?w1)) (rover_at ?r ?w8))))
