; repeated: two :metric sections (the second would silently replace the first)
; domain: ok-domain.pddl
; expect: 8:4: error: given twice, found ':metric'
(define (problem rover-p01) (:domain rover)
  (:objects rover1 - rover wp1 - waypoint)
  (:init (rover_at rover1 wp1) (= (battery rover1) 10))
  (:goal (rover_at rover1 wp1)) (:metric minimize (total-time))
  (:metric minimize (battery rover1)))
