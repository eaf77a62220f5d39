; invalid name: an action name with a dot (take.image)
; expect: 7:12: error: invalid name, found 'take.image'
(define (domain rover)
  (:requirements :strips :typing)
  (:types rover objective)
  (:predicates (have_image ?r - rover ?o - objective))
  (:action take.image
    :parameters (?r - rover ?o - objective)
    :effect (have_image ?r ?o)))
