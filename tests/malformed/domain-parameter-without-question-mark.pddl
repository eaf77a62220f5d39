; a parameter written without its '?' (r instead of ?r)
; expect: 8:18: error: expected variable, found 'r'
(define (domain rover)
  (:requirements :strips :typing)
  (:types rover waypoint)
  (:predicates (rover_at ?r - rover ?w - waypoint))
  (:action teleport
    :parameters (r - rover ?to - waypoint)
    :effect (rover_at ?r ?to)))
