; an initial value that is a word, not a number
; domain: ok-domain.pddl
; expect: 9:25: error: expected number, found 'full'
(define (problem rover-p01)
  (:domain rover)
  (:objects rover1 - rover wp1 - waypoint rock1 - objective)
  (:init
    (rover_at rover1 wp1)
    (= (battery rover1) full))
  (:goal (communicated rock1)))
