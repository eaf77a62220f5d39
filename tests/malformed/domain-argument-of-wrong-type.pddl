; argument of the wrong type in an action: ?w (a waypoint) where a rover is expected
; expect: 12:22: error: argument of the wrong type, found '?w'
(define (domain rover)
  (:requirements :strips :typing)
  (:types rover waypoint)
  (:predicates
    (rover_at ?r - rover ?w - waypoint)
    (charged ?r - rover))
  (:action recharge
    :parameters (?r - rover ?w - waypoint)
    :precondition (rover_at ?r ?w)
    :effect (charged ?w)))
