; capacity: a precondition nested deeper than MAX_DEPTH (24) levels of (and (and ...
; expect: 12:127: error: capacity exceeded: MAX_DEPTH = 24 (every profile; raise it in core/src/limits.rs), found '('
(define (domain rover)
  (:requirements :strips :typing)
  (:types rover waypoint)
  (:predicates
    (rover_at ?r - rover ?w - waypoint)
    (can_traverse ?r - rover ?from - waypoint ?to - waypoint))
  (:action navigate
    :parameters (?r - rover ?from - waypoint ?to - waypoint)
    :precondition
      (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (and (rover_at ?r ?from)))))))))))))))))))))))))))))))
    :effect (rover_at ?r ?to)))
