; a variable in a problem's goal, where only objects are allowed
; domain: ok-domain.pddl
; expect: 8:24: error: undeclared object, found '?o'
(define (problem rover-p01)
  (:domain rover)
  (:objects rover1 - rover wp1 - waypoint rock1 - objective)
  (:init (rover_at rover1 wp1))
  (:goal (communicated ?o)))
