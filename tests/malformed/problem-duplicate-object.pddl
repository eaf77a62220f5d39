; duplicate object: wp1 listed twice in :objects
; domain: ok-domain.pddl
; expect: 8:13: error: duplicate object, found 'wp1'
(define (problem rover-p01)
  (:domain rover)
  (:objects
    rover1 - rover
    wp1 wp2 wp1 - waypoint
    rock1 - objective)
  (:init (rover_at rover1 wp1))
  (:goal (communicated rock1)))
