; duplicate type: rover listed twice in :types
; expect: 5:33: error: duplicate type, found 'rover'
(define (domain rover)
  (:requirements :strips :typing)
  (:types rover waypoint camera rover)
  (:predicates
    (rover_at ?r - rover ?w - waypoint)
    (can_traverse ?r - rover ?from - waypoint ?to - waypoint))
  (:action navigate
    :parameters (?r - rover ?from - waypoint ?to - waypoint)
    :precondition (and (rover_at ?r ?from) (can_traverse ?r ?from ?to))
    :effect (and (not (rover_at ?r ?from)) (rover_at ?r ?to))))
