; a timed initial literal at a negative time
; domain: ok-domain.pddl
; expect: 10:9: error: expected a time at or after 0, found '-5'
(define (problem rover-p01)
  (:domain rover)
  (:objects rover1 - rover wp1 - waypoint rock1 - objective)
  (:init
    (rover_at rover1 wp1)
    (channel_free)
    (at -5 (comm_window))
    (at 120 (not (comm_window))))
  (:goal (communicated rock1)))
