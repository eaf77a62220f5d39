; unsupported: a conditional effect (when) directly in a durative action's effect
; expect: 17:8: error: unsupported: conditional effect (when), found 'when'
(define (domain rover)
  (:requirements :strips :typing :durative-actions)
  (:types rover waypoint)
  (:predicates
    (rover_at ?r - rover ?w - waypoint)
    (dusty ?w - waypoint)
    (lens_dirty ?r - rover))
  (:durative-action navigate
    :parameters (?r - rover ?from - waypoint ?to - waypoint)
    :duration (= ?duration 10)
    :condition (at start (rover_at ?r ?from))
    :effect (and
      (at start (not (rover_at ?r ?from)))
      (at end (rover_at ?r ?to))
      (when (at end (dusty ?to)) (at end (lens_dirty ?r))))))
