; a valid rover domain: the helper the problem files of this corpus are parsed against
(define (domain rover)
  (:requirements :strips :typing :durative-actions :fluents :timed-initial-literals :preferences)
  (:types rover waypoint camera objective)
  (:constants base - waypoint)
  (:predicates
    (rover_at ?r - rover ?w - waypoint)
    (can_traverse ?r - rover ?from - waypoint ?to - waypoint)
    (on_board ?c - camera ?r - rover)
    (visible_from ?o - objective ?w - waypoint)
    (have_image ?r - rover ?o - objective)
    (communicated ?o - objective)
    (channel_free)
    (comm_window))
  (:functions
    (battery ?r - rover)
    (drive_time ?from - waypoint ?to - waypoint)
    (drive_energy ?from - waypoint ?to - waypoint)
    (image_time))

  (:durative-action navigate
    :parameters (?r - rover ?from - waypoint ?to - waypoint)
    :duration (= ?duration (drive_time ?from ?to))
    :condition (and
      (at start (rover_at ?r ?from))
      (at start (can_traverse ?r ?from ?to))
      (at start (>= (battery ?r) (drive_energy ?from ?to))))
    :effect (and
      (at start (not (rover_at ?r ?from)))
      (at start (decrease (battery ?r) (drive_energy ?from ?to)))
      (at end (rover_at ?r ?to))))

  (:durative-action take_image
    :parameters (?r - rover ?c - camera ?o - objective ?w - waypoint)
    :duration (= ?duration (image_time))
    :condition (and
      (over all (rover_at ?r ?w))
      (at start (on_board ?c ?r))
      (at start (visible_from ?o ?w)))
    :effect (at end (have_image ?r ?o)))

  (:action communicate
    :parameters (?r - rover ?o - objective)
    :precondition (and (have_image ?r ?o) (rover_at ?r base) (channel_free) (comm_window))
    :effect (and (communicated ?o) (decrease (battery ?r) 1))))
