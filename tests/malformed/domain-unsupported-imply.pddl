; unsupported: an implication (imply) in a precondition
; expect: 12:42: error: unsupported: implication (imply), found 'imply'
(define (domain rover)
  (:requirements :strips :typing)
  (:types rover waypoint)
  (:predicates
    (rover_at ?r - rover ?w - waypoint)
    (docked ?r - rover)
    (charged ?r - rover))
  (:action undock
    :parameters (?r - rover ?w - waypoint)
    :precondition (and (rover_at ?r ?w) (imply (docked ?r) (charged ?r)))
    :effect (not (docked ?r))))
