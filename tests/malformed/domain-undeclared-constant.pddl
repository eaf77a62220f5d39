; an action names an object that is not a domain constant (base)
; expect: 11:67: error: undeclared object, found 'base'
(define (domain rover)
  (:requirements :strips :typing)
  (:types rover waypoint)
  (:predicates
    (rover_at ?r - rover ?w - waypoint)
    (can_traverse ?r - rover ?from - waypoint ?to - waypoint))
  (:action go_home
    :parameters (?r - rover ?from - waypoint)
    :precondition (and (rover_at ?r ?from) (can_traverse ?r ?from base))
    :effect (and (not (rover_at ?r ?from)) (rover_at ?r base))))
