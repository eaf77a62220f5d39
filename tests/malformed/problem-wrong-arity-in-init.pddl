; wrong arity in :init: rover_at takes 2 arguments, given 1
; domain: ok-domain.pddl
; expect: 11:6: error: expected 2 arguments, given 1, found 'rover_at'
(define (problem rover-p01)
  (:domain rover)
  (:objects
    rover1 - rover
    wp1 wp2 - waypoint
    rock1 - objective)
  (:init
    (rover_at rover1)
    (can_traverse rover1 wp1 wp2))
  (:goal (communicated rock1)))
