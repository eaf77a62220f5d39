; type cycle: waypoint - location and location - waypoint
; expect: 5:48: error: type is its own ancestor, found 'waypoint'
(define (domain rover)
  (:requirements :strips :typing)
  (:types rover waypoint - location location - waypoint)
  (:predicates
    (rover_at ?r - rover ?w - waypoint)
    (can_traverse ?r - rover ?from - waypoint ?to - waypoint))
  (:action navigate
    :parameters (?r - rover ?from - waypoint ?to - waypoint)
    :precondition (and (rover_at ?r ?from) (can_traverse ?r ?from ?to))
    :effect (and (not (rover_at ?r ?from)) (rover_at ?r ?to))))
