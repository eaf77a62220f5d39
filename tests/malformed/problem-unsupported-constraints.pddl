; unsupported: a :constraints section in a problem
; domain: ok-domain.pddl
; expect: 9:4: error: unsupported: constraints section, found ':constraints'
(define (problem rover-p01)
  (:domain rover)
  (:objects rover1 - rover wp1 wp2 - waypoint rock1 - objective)
  (:init (rover_at rover1 wp1))
  (:goal (communicated rock1))
  (:constraints (always (not (rover_at rover1 wp2)))))
