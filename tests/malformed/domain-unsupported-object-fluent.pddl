; unsupported: an object-valued function (- waypoint after the function)
; expect: 9:29: error: unsupported: object-valued function, found 'waypoint'
(define (domain rover)
  (:requirements :strips :typing :fluents)
  (:types rover waypoint)
  (:predicates (rover_at ?r - rover ?w - waypoint))
  (:functions
    (battery ?r - rover) - number
    (location ?r - rover) - waypoint)
  (:action navigate
    :parameters (?r - rover ?from - waypoint ?to - waypoint)
    :precondition (rover_at ?r ?from)
    :effect (and (not (rover_at ?r ?from)) (rover_at ?r ?to))))
