; an effect timed 'over all', which only conditions may be
; expect: 14:19: error: expected 'at start' or 'at end', found 'over'
(define (domain rover)
  (:requirements :strips :typing :durative-actions)
  (:types rover objective waypoint)
  (:predicates
    (rover_at ?r - rover ?w - waypoint)
    (busy ?r - rover)
    (have_image ?r - rover ?o - objective))
  (:durative-action take_image
    :parameters (?r - rover ?o - objective ?w - waypoint)
    :duration (= ?duration 5)
    :condition (over all (rover_at ?r ?w))
    :effect (and (over all (busy ?r)) (at end (have_image ?r ?o)))))
