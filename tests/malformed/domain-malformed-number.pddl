; malformed number: a decimal comma (2,5) in a numeric effect
; expect: 11:85: error: malformed number, found '2,5'
(define (domain rover)
  (:requirements :strips :typing :fluents)
  (:types rover waypoint)
  (:predicates (rover_at ?r - rover ?w - waypoint))
  (:functions (battery ?r - rover))
  (:action navigate
    :parameters (?r - rover ?from - waypoint ?to - waypoint)
    :precondition (and (rover_at ?r ?from) (>= (battery ?r) 3))
    :effect (and (not (rover_at ?r ?from)) (rover_at ?r ?to) (decrease (battery ?r) 2,5))))
