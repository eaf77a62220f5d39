; a parameter of an either type one of whose members is not declared
; expect: 7:33: error: undeclared type, found 'lander'
(define (domain rover)
  (:requirements :strips :typing)
  (:types rover waypoint)
  (:predicates
    (located ?x - (either rover lander) ?w - waypoint)
    (rover_at ?r - rover ?w - waypoint))
  (:action navigate
    :parameters (?r - rover ?from - waypoint ?to - waypoint)
    :precondition (rover_at ?r ?from)
    :effect (and (not (rover_at ?r ?from)) (rover_at ?r ?to))))
