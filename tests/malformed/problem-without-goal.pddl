; missing: a problem without :goal
; domain: ok-domain.pddl
; expect: 7:32: error: missing (:goal ...), found ')'
(define (problem rover-p01)
  (:domain rover)
  (:objects rover1 - rover wp1 - waypoint)
  (:init (rover_at rover1 wp1)))
