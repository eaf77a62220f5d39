; unsupported: a preference inside an action's precondition (only goals may hold preferences)
; expect: 12:73: error: unsupported: preference outside the goal, found 'preference'
(define (domain rover)
  (:requirements :strips :typing :preferences)
  (:types rover waypoint)
  (:predicates
    (rover_at ?r - rover ?w - waypoint)
    (can_traverse ?r - rover ?from - waypoint ?to - waypoint)
    (sunlit ?w - waypoint))
  (:action navigate
    :parameters (?r - rover ?from - waypoint ?to - waypoint)
    :precondition (and (rover_at ?r ?from) (can_traverse ?r ?from ?to) (preference light (sunlit ?to)))
    :effect (and (not (rover_at ?r ?from)) (rover_at ?r ?to))))
