; number with too many decimals: 1.1234567 has 7, at most 6 are kept
; domain: ok-domain.pddl
; expect: 11:29: error: number has more than 6 decimal places, found '1.1234567'
(define (problem rover-p01)
  (:domain rover)
  (:objects rover1 - rover wp1 wp2 - waypoint rock1 - objective)
  (:init
    (rover_at rover1 wp1)
    (can_traverse rover1 wp1 wp2)
    (= (battery rover1) 50)
    (= (drive_time wp1 wp2) 1.1234567))
  (:goal (communicated rock1)))
