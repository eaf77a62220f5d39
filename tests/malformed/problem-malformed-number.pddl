; malformed number: an exponent (1e3) in an initial value
; domain: ok-domain.pddl
; expect: 10:25: error: malformed number, found '1e3'
(define (problem rover-p01)
  (:domain rover)
  (:objects rover1 - rover wp1 wp2 - waypoint rock1 - objective)
  (:init
    (rover_at rover1 wp1)
    (can_traverse rover1 wp1 wp2)
    (= (battery rover1) 1e3))
  (:goal (communicated rock1)))
