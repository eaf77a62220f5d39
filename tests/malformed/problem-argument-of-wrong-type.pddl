; argument of the wrong type: a waypoint where rover_at expects a rover
; domain: ok-domain.pddl
; expect: 11:15: error: argument of the wrong type, found 'wp2'
(define (problem rover-p01)
  (:domain rover)
  (:objects
    rover1 - rover
    wp1 wp2 - waypoint
    rock1 - objective)
  (:init
    (rover_at wp2 wp1)
    (can_traverse rover1 wp1 wp2))
  (:goal (communicated rock1)))
