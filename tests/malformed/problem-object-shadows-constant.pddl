; duplicate object: the problem redeclares the domain constant base
; domain: ok-domain.pddl
; expect: 8:9: error: duplicate object, found 'base'
(define (problem rover-p01)
  (:domain rover)
  (:objects
    rover1 - rover
    wp1 base - waypoint
    rock1 - objective)
  (:init (rover_at rover1 wp1))
  (:goal (communicated rock1)))
