; unsupported: an either type in a predicate parameter
; expect: 7:19: error: unsupported: either type, found '('
(define (domain rover)
  (:requirements :strips :typing)
  (:types rover lander waypoint)
  (:predicates
    (located ?x - (either rover lander) ?w - waypoint)
    (rover_at ?r - rover ?w - waypoint))
  (:action navigate
    :parameters (?r - rover ?from - waypoint ?to - waypoint)
    :precondition (rover_at ?r ?from)
    :effect (and (not (rover_at ?r ?from)) (rover_at ?r ?to))))
