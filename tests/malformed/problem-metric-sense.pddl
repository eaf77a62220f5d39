; a metric that is neither minimize nor maximize (British spelling)
; domain: ok-domain.pddl
; expect: 9:12: error: expected 'minimize' or 'maximize', found 'minimise'
(define (problem rover-p01)
  (:domain rover)
  (:objects rover1 - rover wp1 - waypoint rock1 - objective)
  (:init (rover_at rover1 wp1))
  (:goal (communicated rock1))
  (:metric minimise (total-time)))
