; duplicate function: battery declared twice
; expect: 10:6: error: duplicate function, found 'battery'
(define (domain rover)
  (:requirements :strips :typing :fluents)
  (:types rover waypoint)
  (:predicates (rover_at ?r - rover ?w - waypoint))
  (:functions
    (battery ?r - rover)
    (drive_energy ?from - waypoint ?to - waypoint)
    (battery ?r - rover))
  (:action navigate
    :parameters (?r - rover ?from - waypoint ?to - waypoint)
    :precondition (and (rover_at ?r ?from) (>= (battery ?r) (drive_energy ?from ?to)))
    :effect (and (not (rover_at ?r ?from)) (rover_at ?r ?to) (decrease (battery ?r) (drive_energy ?from ?to)))))
