; the problem names another domain (satellite) than the one it is parsed against (rover)
; domain: ok-domain.pddl
; expect: 5:12: error: problem is for another domain, found 'satellite'
(define (problem rover-p01)
  (:domain satellite)
  (:objects rover1 - rover wp1 - waypoint rock1 - objective)
  (:init (rover_at rover1 wp1))
  (:goal (communicated rock1)))
