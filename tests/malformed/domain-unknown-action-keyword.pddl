; a misspelt action keyword (:preconditions for :precondition)
; expect: 11:5: error: expected action keyword, found ':preconditions'
(define (domain rover)
  (:requirements :strips :typing)
  (:types rover waypoint)
  (:predicates
    (rover_at ?r - rover ?w - waypoint)
    (can_traverse ?r - rover ?from - waypoint ?to - waypoint))
  (:action navigate
    :parameters (?r - rover ?from - waypoint ?to - waypoint)
    :preconditions (and (rover_at ?r ?from) (can_traverse ?r ?from ?to))
    :effect (and (not (rover_at ?r ?from)) (rover_at ?r ?to))))
