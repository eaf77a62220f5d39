; undeclared function in an initial value (charge, where the domain has battery)
; domain: ok-domain.pddl
; expect: 9:9: error: undeclared function, found 'charge'
(define (problem rover-p01)
  (:domain rover)
  (:objects rover1 - rover wp1 - waypoint rock1 - objective)
  (:init
    (rover_at rover1 wp1)
    (= (charge rover1) 50))
  (:goal (communicated rock1)))
