; unsupported: a universal quantifier (forall) in an effect
; expect: 12:14: error: unsupported: quantifier (forall/exists), found 'forall'
(define (domain rover)
  (:requirements :strips :typing)
  (:types rover waypoint)
  (:predicates
    (rover_at ?r - rover ?w - waypoint)
    (visited ?r - rover ?w - waypoint))
  (:action reset_map
    :parameters (?r - rover ?home - waypoint)
    :precondition (rover_at ?r ?home)
    :effect (forall (?w - waypoint) (not (visited ?r ?w)))))
