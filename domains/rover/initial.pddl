;; The rover's state before any goal arrives (paper section 4.2, Fig. 2): the Planning Reactor's world
;; starts from it. Goals arrive as tokens on the Mission timeline; the objects they mention, and the
;; path planner's numbers for the relevant waypoints and headings, are added when a problem is written.
(define (problem initial)
  (:domain gotcha)
  (:objects r1 - robot w0-0 - waypoint h0-0 - heading)
  (:init
    (robot_at r1 w0-0) (robot_stopped r1)
    (ptu_at r1 h0-0) (ptu_free r1) (camera_free r1) (comm_free r1)
    (comm_visible)
    (= (battery r1) 100)
    (= (picture_time) 2) (= (comm_time) 5))
  (:goal (and)))
