; unsupported: a goal preference without a name
; domain: ok-domain.pddl
; expect: 8:37: error: unsupported: preference without a name, found 'preference'
(define (problem rover-p01)
  (:domain rover)
  (:objects rover1 - rover wp1 - waypoint rock1 - objective)
  (:init (rover_at rover1 wp1) (channel_free))
  (:goal (and (communicated rock1) (preference (rover_at rover1 base)))))
