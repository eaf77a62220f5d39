; binary '-' given three operands
; expect: 11:52: error: expected ')' after two operands, found '1'
(define (domain rover)
  (:requirements :strips :typing :fluents)
  (:types rover)
  (:predicates (idle ?r - rover))
  (:functions (battery ?r - rover) (reserve ?r - rover))
  (:action idle_drain
    :parameters (?r - rover)
    :precondition (idle ?r)
    :effect (assign (reserve ?r) (- (battery ?r) 5 1))))
