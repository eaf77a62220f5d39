; undeclared type in a predicate parameter (robot, where only rover is declared)
; expect: 7:20: error: undeclared type, found 'robot'
(define (domain rover)
  (:requirements :strips :typing)
  (:types rover waypoint)
  (:predicates
    (rover_at ?r - robot ?w - waypoint)
    (can_traverse ?r - rover ?from - waypoint ?to - waypoint))
  (:action navigate
    :parameters (?r - rover ?from - waypoint ?to - waypoint)
    :precondition (and (rover_at ?r ?from) (can_traverse ?r ?from ?to))
    :effect (and (not (rover_at ?r ?from)) (rover_at ?r ?to))))
