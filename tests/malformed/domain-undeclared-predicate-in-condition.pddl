; undeclared predicate in a precondition (at, where the domain has rover_at)
; expect: 11:25: error: undeclared predicate, found 'at'
(define (domain rover)
  (:requirements :strips :typing)
  (:types rover waypoint)
  (:predicates
    (rover_at ?r - rover ?w - waypoint)
    (can_traverse ?r - rover ?from - waypoint ?to - waypoint))
  (:action navigate
    :parameters (?r - rover ?from - waypoint ?to - waypoint)
    :precondition (and (at ?r ?from) (can_traverse ?r ?from ?to))
    :effect (and (not (rover_at ?r ?from)) (rover_at ?r ?to))))
