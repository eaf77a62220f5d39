; undeclared function in a numeric effect (energy, where the domain has battery)
; expect: 13:73: error: undeclared function, found 'energy'
(define (domain rover)
  (:requirements :strips :typing :fluents)
  (:types rover waypoint)
  (:predicates
    (rover_at ?r - rover ?w - waypoint)
    (can_traverse ?r - rover ?from - waypoint ?to - waypoint))
  (:functions (battery ?r - rover))
  (:action navigate
    :parameters (?r - rover ?from - waypoint ?to - waypoint)
    :precondition (and (rover_at ?r ?from) (can_traverse ?r ?from ?to) (>= (battery ?r) 2))
    :effect (and (not (rover_at ?r ?from)) (rover_at ?r ?to) (decrease (energy ?r) 2))))
