; missing: a durative action without :duration
; expect: 5:21: error: missing :duration, found 'navigate'
(define (domain rover)
  (:requirements :typing :durative-actions) (:types rover waypoint) (:predicates (rover_at ?r - rover ?w - waypoint))
  (:durative-action navigate
    :parameters (?r - rover ?from ?to - waypoint)
    :condition (at start (rover_at ?r ?from))
    :effect (and (at start (not (rover_at ?r ?from))) (at end (rover_at ?r ?to)))))
