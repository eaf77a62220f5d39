; undeclared type in :constants (lander is not among the types)
; expect: 6:41: error: undeclared type, found 'lander'
(define (domain rover)
  (:requirements :strips :typing)
  (:types rover waypoint)
  (:constants base - waypoint general - lander)
  (:predicates
    (rover_at ?r - rover ?w - waypoint)
    (can_traverse ?r - rover ?from - waypoint ?to - waypoint))
  (:action navigate
    :parameters (?r - rover ?from - waypoint ?to - waypoint)
    :precondition (and (rover_at ?r ?from) (can_traverse ?r ?from ?to))
    :effect (and (not (rover_at ?r ?from)) (rover_at ?r ?to))))
