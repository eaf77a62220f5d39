;; The rover of initial.pddl with a file store: four empty files an experiment (a complex goal,
;; Experimenting(waypoint, heading1, heading2)) stores its pictures in. Goals that name their file
;; (Communicating(f1, w4-5, h35-45)) do not need it.
(define (problem initial)
  (:domain gotcha)
  (:objects r1 - robot w0-0 - waypoint h0-0 - heading s1 s2 s3 s4 - file)
  (:init
    (robot_at r1 w0-0) (robot_stopped r1)
    (ptu_at r1 h0-0) (ptu_free r1) (camera_free r1) (comm_free r1)
    (comm_visible)
    (file_empty s1) (file_empty s2) (file_empty s3) (file_empty s4)
    (= (battery r1) 100)
    (= (picture_time) 2) (= (comm_time) 5))
  (:goal (and)))
