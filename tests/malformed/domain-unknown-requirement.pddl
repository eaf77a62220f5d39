; unknown requirement: no PDDL version defines :teleportation
; expect: 4:34: error: unknown requirement, found ':teleportation'
(define (domain rover)
  (:requirements :strips :typing :teleportation)
  (:types rover waypoint)
  (:predicates (rover_at ?r - rover ?w - waypoint))
  (:action beam
    :parameters (?r - rover ?from - waypoint ?to - waypoint)
    :precondition (rover_at ?r ?from)
    :effect (and (not (rover_at ?r ?from)) (rover_at ?r ?to))))
