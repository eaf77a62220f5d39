; wrong arity in a precondition: can_traverse takes 3 arguments, given 2
; expect: 11:45: error: expected 3 arguments, given 2, found 'can_traverse'
(define (domain rover)
  (:requirements :strips :typing)
  (:types rover waypoint)
  (:predicates
    (rover_at ?r - rover ?w - waypoint)
    (can_traverse ?r - rover ?from - waypoint ?to - waypoint))
  (:action navigate
    :parameters (?r - rover ?from - waypoint ?to - waypoint)
    :precondition (and (rover_at ?r ?from) (can_traverse ?r ?to))
    :effect (and (not (rover_at ?r ?from)) (rover_at ?r ?to))))
