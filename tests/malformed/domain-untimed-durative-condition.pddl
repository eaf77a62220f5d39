; a durative condition without its time specifier (at start / over all / at end)
; expect: 15:8: error: expected 'at start', 'over all' or 'at end', found 'rover_at'
(define (domain rover)
  (:requirements :strips :typing :durative-actions)
  (:types rover objective waypoint)
  (:predicates
    (rover_at ?r - rover ?w - waypoint)
    (visible_from ?o - objective ?w - waypoint)
    (have_image ?r - rover ?o - objective))
  (:durative-action take_image
    :parameters (?r - rover ?o - objective ?w - waypoint)
    :duration (= ?duration 5)
    :condition (and
      (at start (visible_from ?o ?w))
      (rover_at ?r ?w))
    :effect (at end (have_image ?r ?o))))
