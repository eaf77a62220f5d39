; unsupported: a negative literal in :init (the initial state is closed-world)
; domain: ok-domain.pddl
; expect: 9:6: error: unsupported: negative literal in :init, found 'not'
(define (problem rover-p01)
  (:domain rover)
  (:objects rover1 - rover wp1 wp2 - waypoint rock1 - objective)
  (:init
    (rover_at rover1 wp1)
    (not (rover_at rover1 wp2))
    (channel_free))
  (:goal (communicated rock1)))
