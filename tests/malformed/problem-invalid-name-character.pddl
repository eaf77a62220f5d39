; invalid name: an object with a character PDDL names cannot hold (w@1)
; domain: ok-domain.pddl
; expect: 6:32: error: invalid name, found 'w@1'
(define (problem rover-p01)
  (:domain rover)
  (:objects rover1 - rover wp1 w@1 - waypoint rock1 - objective)
  (:init (rover_at rover1 wp1))
  (:goal (communicated rock1)))
