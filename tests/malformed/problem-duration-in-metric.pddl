; ?duration in a problem: the metric minimises ?duration instead of total-time
; domain: ok-domain.pddl
; expect: 9:21: error: ?duration outside a durative action, found '?duration'
(define (problem rover-p01)
  (:domain rover)
  (:objects rover1 - rover wp1 - waypoint rock1 - objective)
  (:init (rover_at rover1 wp1) (= (battery rover1) 50))
  (:goal (communicated rock1))
  (:metric minimize ?duration))
