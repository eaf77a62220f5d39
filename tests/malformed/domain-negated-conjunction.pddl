; unsupported: negation of a compound condition, (not (and ...))
; expect: 12:50: error: unsupported: negation of a compound condition, found 'and'
(define (domain rover)
  (:requirements :strips :typing :negative-preconditions)
  (:types rover waypoint)
  (:predicates
    (rover_at ?r - rover ?w - waypoint)
    (stuck ?r - rover)
    (low_battery ?r - rover))
  (:action navigate
    :parameters (?r - rover ?from - waypoint ?to - waypoint)
    :precondition (and (rover_at ?r ?from) (not (and (stuck ?r) (low_battery ?r))))
    :effect (and (not (rover_at ?r ?from)) (rover_at ?r ?to))))
