; capacity: a metric expression nested deeper than MAX_DEPTH (24)
; domain: ok-domain.pddl
; expect: 10:125: error: capacity exceeded: MAX_DEPTH = 24 (every profile; raise it in core/src/limits.rs), found '('
(define (problem rover-p01)
  (:domain rover)
  (:objects rover1 - rover wp1 - waypoint rock1 - objective)
  (:init (rover_at rover1 wp1) (= (battery rover1) 50))
  (:goal (communicated rock1))
  (:metric minimize
    (+ 1 (+ 1 (+ 1 (+ 1 (+ 1 (+ 1 (+ 1 (+ 1 (+ 1 (+ 1 (+ 1 (+ 1 (+ 1 (+ 1 (+ 1 (+ 1 (+ 1 (+ 1 (+ 1 (+ 1 (+ 1 (+ 1 (+ 1 (+ 1 (+ 1 (+ 1 (+ 1 (+ 1 (+ 1 (+ 1 (total-time)))))))))))))))))))))))))))))))))
