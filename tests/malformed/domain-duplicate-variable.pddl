; duplicate variable: ?from named twice in one parameter list
; expect: 10:46: error: duplicate variable, found '?from'
(define (domain rover)
  (:requirements :strips :typing)
  (:types rover waypoint)
  (:predicates
    (rover_at ?r - rover ?w - waypoint)
    (can_traverse ?r - rover ?from - waypoint ?to - waypoint))
  (:action navigate
    :parameters (?r - rover ?from - waypoint ?from - waypoint)
    :precondition (and (rover_at ?r ?from) (can_traverse ?r ?from ?from))
    :effect (and (not (rover_at ?r ?from)) (rover_at ?r ?from))))
