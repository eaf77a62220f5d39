; bad time specifier in a durative condition: (at middle ...)
; expect: 15:11: error: expected 'start' or 'end', found 'middle'
(define (domain rover)
  (:requirements :strips :typing :durative-actions)
  (:types rover camera objective waypoint)
  (:predicates
    (rover_at ?r - rover ?w - waypoint)
    (visible_from ?o - objective ?w - waypoint)
    (have_image ?r - rover ?o - objective))
  (:durative-action take_image
    :parameters (?r - rover ?o - objective ?w - waypoint)
    :duration (= ?duration 5)
    :condition (and
      (at start (visible_from ?o ?w))
      (at middle (rover_at ?r ?w)))
    :effect (at end (have_image ?r ?o))))
