; ?duration in an instantaneous (non-durative) action
; expect: 11:85: error: ?duration outside a durative action, found '?duration'
(define (domain rover)
  (:requirements :strips :typing :fluents)
  (:types rover waypoint)
  (:predicates (rover_at ?r - rover ?w - waypoint))
  (:functions (battery ?r - rover))
  (:action navigate
    :parameters (?r - rover ?from - waypoint ?to - waypoint)
    :precondition (rover_at ?r ?from)
    :effect (and (not (rover_at ?r ?from)) (rover_at ?r ?to) (decrease (battery ?r) ?duration))))
