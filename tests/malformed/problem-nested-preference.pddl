; unsupported: a preference nested inside another preference
; domain: ok-domain.pddl
; expect: 9:61: error: unsupported: preference outside the goal, found 'preference'
(define (problem rover-p01)
  (:domain rover)
  (:objects rover1 - rover wp1 - waypoint rock1 - objective)
  (:init (rover_at rover1 wp1) (channel_free))
  (:goal (and (communicated rock1)
              (preference home (and (rover_at rover1 base) (preference idle (channel_free)))))))
