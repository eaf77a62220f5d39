; unsupported: a conditional effect (when)
; expect: 13:63: error: unsupported: conditional effect (when), found 'when'
(define (domain rover)
  (:requirements :strips :typing)
  (:types rover waypoint)
  (:predicates
    (rover_at ?r - rover ?w - waypoint)
    (dusty ?w - waypoint)
    (lens_dirty ?r - rover))
  (:action navigate
    :parameters (?r - rover ?from - waypoint ?to - waypoint)
    :precondition (rover_at ?r ?from)
    :effect (and (not (rover_at ?r ?from)) (rover_at ?r ?to) (when (dusty ?to) (lens_dirty ?r)))))
