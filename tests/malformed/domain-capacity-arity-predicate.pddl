; capacity: a predicate with 9 parameters, more than MAX_ARITY (8)
; expect: 8:58: error: capacity exceeded: MAX_ARITY = 8 (every profile; raise it in core/src/limits.rs), found '?w8'
(define (domain rover)
  (:requirements :strips :typing)
  (:types rover waypoint)
  (:predicates
    (rover_at ?r - rover ?w - waypoint)
    (survey_route ?r - rover ?w1 ?w2 ?w3 ?w4 ?w5 ?w6 ?w7 ?w8 - waypoint))
  (:action drive
    :parameters (?r - rover ?from ?to - waypoint)
    :precondition (rover_at ?r ?from)
    :effect (and (not (rover_at ?r ?from)) (rover_at ?r ?to))))
