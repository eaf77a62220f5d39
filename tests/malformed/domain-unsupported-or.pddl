; unsupported: a disjunction (or) in a precondition
; expect: 12:25: error: unsupported: disjunction (or), found 'or'
(define (domain rover)
  (:requirements :strips :typing)
  (:types rover waypoint)
  (:predicates
    (rover_at ?r - rover ?w - waypoint)
    (can_traverse ?r - rover ?from - waypoint ?to - waypoint))
  (:action navigate
    :parameters (?r - rover ?from - waypoint ?to - waypoint)
    :precondition (and (rover_at ?r ?from)
                       (or (can_traverse ?r ?from ?to) (can_traverse ?r ?to ?from)))
    :effect (and (not (rover_at ?r ?from)) (rover_at ?r ?to))))
