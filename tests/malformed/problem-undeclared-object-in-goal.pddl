; undeclared object in the goal (rock7 is not among the objects)
; domain: ok-domain.pddl
; expect: 14:50: error: undeclared object, found 'rock7'
(define (problem rover-p01)
  (:domain rover)
  (:objects
    rover1 - rover
    wp1 wp2 - waypoint
    rock1 - objective)
  (:init
    (rover_at rover1 wp1)
    (can_traverse rover1 wp1 wp2)
    (= (battery rover1) 50))
  (:goal (and (communicated rock1) (communicated rock7))))
