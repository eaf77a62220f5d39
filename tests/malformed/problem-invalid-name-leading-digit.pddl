; invalid name: an object starting with a digit (3abc)
; domain: ok-domain.pddl
; expect: 6:32: error: invalid name, found '3abc'
(define (problem rover-p01)
  (:domain rover)
  (:objects rover1 - rover wp1 3abc - waypoint rock1 - objective)
  (:init (rover_at rover1 wp1))
  (:goal (communicated rock1)))
