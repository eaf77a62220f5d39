; repeated: an action keyword given twice (the first condition would silently be lost)
; expect: 9:5: error: given twice, found ':condition'
(define (domain rover)
  (:requirements :typing :durative-actions) (:types rover waypoint) (:predicates (rover_at ?r - rover ?w - waypoint))
  (:durative-action navigate
    :parameters (?r - rover ?from ?to - waypoint)
    :duration (= ?duration 5)
    :condition (at start (rover_at ?r ?from))
    :condition (over all (rover_at ?r ?from))
    :effect (and (at start (not (rover_at ?r ?from))) (at end (rover_at ?r ?to)))))
