; unsupported: a constant of an either type (one object of several types at once)
; expect: 6:22: error: unsupported: either type, found '(either rover lander)'
(define (domain rover)
  (:requirements :strips :typing)
  (:types rover lander waypoint)
  (:constants base - (either rover lander))
  (:predicates
    (rover_at ?r - rover ?w - waypoint))
  (:action navigate
    :parameters (?r - rover ?from - waypoint ?to - waypoint)
    :precondition (rover_at ?r ?from)
    :effect (and (not (rover_at ?r ?from)) (rover_at ?r ?to))))
