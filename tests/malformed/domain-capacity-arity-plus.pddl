; capacity: an n-ary + with 9 operands, more than MAX_ARITY (8)
; expect: 12:8: error: capacity exceeded: MAX_ARITY = 8 (every profile; raise it in core/src/limits.rs), found '+'
(define (domain rover)
  (:requirements :strips :typing :fluents)
  (:types rover waypoint)
  (:predicates (rover_at ?r - rover ?w - waypoint))
  (:functions (odometer ?r - rover) (leg ?w - waypoint))
  (:action drive_loop
    :parameters (?r - rover ?a ?b ?c ?d - waypoint)
    :precondition (rover_at ?r ?a)
    :effect (increase (odometer ?r)
      (+ (leg ?a) (leg ?b) (leg ?c) (leg ?d) (leg ?a) (leg ?b) (leg ?c) (leg ?d) 1))))
