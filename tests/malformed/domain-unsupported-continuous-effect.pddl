; unsupported: a continuous effect (#t) inside a timed effect
; expect: 14:41: error: unsupported: continuous effect (#t), found '#t'
(define (domain rover)
  (:requirements :strips :typing :durative-actions :fluents)
  (:types rover waypoint)
  (:predicates (rover_at ?r - rover ?w - waypoint))
  (:functions (battery ?r - rover) (drive_time ?from ?to - waypoint))
  (:durative-action navigate
    :parameters (?r - rover ?from - waypoint ?to - waypoint)
    :duration (= ?duration (drive_time ?from ?to))
    :condition (at start (rover_at ?r ?from))
    :effect (and
      (at start (not (rover_at ?r ?from)))
      (at end (decrease (battery ?r) (* #t 0.5)))
      (at end (rover_at ?r ?to)))))
