; 9 arguments to a predicate of the maximal arity 8 (arguments are bounded by the arity)
; expect: 9:14: error: expected 8 arguments, given 9, found 'route'
(define (domain rover)
  (:requirements :strips :typing)
  (:types waypoint)
  (:predicates (route ?w1 ?w2 ?w3 ?w4 ?w5 ?w6 ?w7 ?w8 - waypoint))
  (:action plan_route
    :parameters (?a ?b ?c ?d ?e ?f ?g ?h - waypoint)
    :effect (route ?a ?b ?c ?d ?e ?f ?g ?h ?h)))
