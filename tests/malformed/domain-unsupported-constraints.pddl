; unsupported: a :constraints section in a domain
; expect: 12:4: error: unsupported: constraints section, found ':constraints'
(define (domain rover)
  (:requirements :strips :typing)
  (:types rover waypoint)
  (:constants hazard - waypoint)
  (:predicates (rover_at ?r - rover ?w - waypoint))
  (:action navigate
    :parameters (?r - rover ?from - waypoint ?to - waypoint)
    :precondition (rover_at ?r ?from)
    :effect (and (not (rover_at ?r ?from)) (rover_at ?r ?to)))
  (:constraints (forall (?r - rover) (always (not (rover_at ?r hazard))))))
