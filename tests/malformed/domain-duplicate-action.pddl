; duplicate action: navigate defined twice
; expect: 13:12: error: duplicate action, found 'navigate'
(define (domain rover)
  (:requirements :strips :typing)
  (:types rover waypoint)
  (:predicates
    (rover_at ?r - rover ?w - waypoint)
    (can_traverse ?r - rover ?from - waypoint ?to - waypoint))
  (:action navigate
    :parameters (?r - rover ?from - waypoint ?to - waypoint)
    :precondition (and (rover_at ?r ?from) (can_traverse ?r ?from ?to))
    :effect (and (not (rover_at ?r ?from)) (rover_at ?r ?to)))
  (:action navigate
    :parameters (?r - rover ?from - waypoint ?to - waypoint)
    :precondition (and (rover_at ?r ?from) (can_traverse ?r ?to ?from))
    :effect (and (not (rover_at ?r ?from)) (rover_at ?r ?to))))
