;; The seed mission as the Planning Reactor generates it on board (paper section 4.2, Fig. 3): only the
;; objects the initial state and the two goals mention, and the path-planner values for their pairs of
;; waypoints (10 s and 1 battery unit per grid step, as in tests/bench/gotcha/p00-seed.pddl, which lists
;; the whole 7x7 grid). G1 is hard; G2 is soft with priority 8, so its penalty is max_time + 50 * 8 = 500.
(define (problem seed)
  (:domain gotcha)
  (:objects
    r1 - robot
    w0-0 w4-5 w5-2 - waypoint
    h0-0 h35-45 h55-45 - heading
    f1 f2 - file)
  (:init
    (robot_at r1 w0-0) (robot_stopped r1)
    (ptu_at r1 h0-0) (ptu_free r1) (camera_free r1) (comm_free r1)
    (comm_visible)
    (file_empty f1) (file_empty f2)
    (= (battery r1) 100)
    (= (picture_time) 2) (= (comm_time) 5)
    (= (ptu_time h0-0 h35-45) 4) (= (ptu_time h0-0 h55-45) 5)
    (= (ptu_time h35-45 h0-0) 4) (= (ptu_time h35-45 h55-45) 1)
    (= (ptu_time h55-45 h0-0) 5) (= (ptu_time h55-45 h35-45) 1)
    (connected w0-0 w4-5) (= (pathplanner_time w0-0 w4-5) 90) (= (pathplanner_battery w0-0 w4-5) 9)
    (connected w0-0 w5-2) (= (pathplanner_time w0-0 w5-2) 70) (= (pathplanner_battery w0-0 w5-2) 7)
    (connected w4-5 w0-0) (= (pathplanner_time w4-5 w0-0) 90) (= (pathplanner_battery w4-5 w0-0) 9)
    (connected w4-5 w5-2) (= (pathplanner_time w4-5 w5-2) 40) (= (pathplanner_battery w4-5 w5-2) 4)
    (connected w5-2 w0-0) (= (pathplanner_time w5-2 w0-0) 70) (= (pathplanner_battery w5-2 w0-0) 7)
    (connected w5-2 w4-5) (= (pathplanner_time w5-2 w4-5) 40) (= (pathplanner_battery w5-2 w4-5) 4))
  (:goal (and
    (mission_communicating f1 w4-5 h35-45)
    (preference g0 (mission_communicating f2 w5-2 h55-45))))
  (:metric minimize (+ (total-time) (* 500 (is-violated g0)))))
