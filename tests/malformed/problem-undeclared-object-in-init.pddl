; undeclared object in :init (wp9 is not among the objects)
; domain: ok-domain.pddl
; expect: 13:30: error: undeclared object, found 'wp9'
(define (problem rover-p01)
  (:domain rover)
  (:objects
    rover1 - rover
    wp1 wp2 - waypoint
    rock1 - objective)
  (:init
    (rover_at rover1 wp1)
    (can_traverse rover1 wp1 wp2)
    (can_traverse rover1 wp2 wp9)
    (= (battery rover1) 50))
  (:goal (communicated rock1)))
