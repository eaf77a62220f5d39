; is-violated of a preference the goal never declares (away, where the goal has home)
; domain: ok-domain.pddl
; expect: 9:81: error: undeclared preference, found 'away'
(define (problem rover-p01)
  (:domain rover)
  (:objects rover1 - rover wp1 - waypoint rock1 - objective)
  (:init (rover_at rover1 wp1) (channel_free))
  (:goal (and (communicated rock1) (preference home (rover_at rover1 base))))
  (:metric minimize (+ (total-time) (* 10 (is-violated home)) (* 5 (is-violated away)))))
