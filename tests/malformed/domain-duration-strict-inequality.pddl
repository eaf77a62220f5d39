; a duration constraint with a strict inequality (<), which PDDL 2.1 does not allow
; expect: 9:38: error: expected '=', '<=' or '>=', found '<'
(define (domain rover)
  (:requirements :strips :typing :durative-actions :duration-inequalities)
  (:types rover waypoint)
  (:predicates (rover_at ?r - rover ?w - waypoint))
  (:durative-action navigate
    :parameters (?r - rover ?from - waypoint ?to - waypoint)
    :duration (and (>= ?duration 5) (< ?duration 20))
    :condition (at start (rover_at ?r ?from))
    :effect (and (at start (not (rover_at ?r ?from))) (at end (rover_at ?r ?to)))))
