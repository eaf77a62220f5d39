; undeclared type in :objects (location, where the domain has waypoint)
; domain: ok-domain.pddl
; expect: 8:15: error: undeclared type, found 'location'
(define (problem rover-p01)
  (:domain rover)
  (:objects
    rover1 - rover
    wp1 wp2 - location
    rock1 - objective)
  (:init
    (rover_at rover1 wp1)
    (can_traverse rover1 wp1 wp2))
  (:goal (communicated rock1)))
