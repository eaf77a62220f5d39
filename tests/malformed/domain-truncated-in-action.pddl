; truncated file: the input ends inside an action's effect
; expect: 13:1: error: unexpected end of input, expected '(' before an effect
(define (domain rover)
  (:requirements :strips :typing)
  (:types rover waypoint)
  (:predicates
    (rover_at ?r - rover ?w - waypoint)
    (can_traverse ?r - rover ?from - waypoint ?to - waypoint))
  (:action navigate
    :parameters (?r - rover ?from - waypoint ?to - waypoint)
    :precondition (and (rover_at ?r ?from) (can_traverse ?r ?from ?to))
    :effect (and (not (rover_at ?r ?from))
