; unsupported: an existential quantifier (exists) in a precondition
; expect: 11:35: error: unsupported: quantifier (forall/exists), found 'exists'
(define (domain rover)
  (:requirements :strips :typing)
  (:types rover waypoint)
  (:predicates
    (rover_at ?r - rover ?w - waypoint)
    (lost ?r - rover))
  (:action declare_found
    :parameters (?r - rover)
    :precondition (and (lost ?r) (exists (?w - waypoint) (rover_at ?r ?w)))
    :effect (not (lost ?r))))
