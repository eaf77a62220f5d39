; unsupported: a preference inside a timed condition of a durative action
; expect: 12:61: error: unsupported: preference outside the goal, found 'preference'
(define (domain rover)
  (:requirements :strips :typing :durative-actions :preferences)
  (:types rover waypoint)
  (:predicates
    (rover_at ?r - rover ?w - waypoint)
    (sunlit ?w - waypoint))
  (:durative-action navigate
    :parameters (?r - rover ?from - waypoint ?to - waypoint)
    :duration (= ?duration 10)
    :condition (and (at start (rover_at ?r ?from)) (at end (preference light (sunlit ?to))))
    :effect (and (at start (not (rover_at ?r ?from))) (at end (rover_at ?r ?to)))))
