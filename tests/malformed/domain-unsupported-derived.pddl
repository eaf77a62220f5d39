; unsupported: a derived predicate (:derived)
; expect: 10:4: error: unsupported: derived predicate, found ':derived'
(define (domain rover)
  (:requirements :strips :typing)
  (:types rover waypoint)
  (:constants base - waypoint)
  (:predicates
    (rover_at ?r - rover ?w - waypoint)
    (at_base ?r - rover))
  (:derived (at_base ?r - rover) (rover_at ?r base))
  (:action drive_home
    :parameters (?r - rover ?from - waypoint)
    :precondition (rover_at ?r ?from)
    :effect (and (not (rover_at ?r ?from)) (rover_at ?r base))))
