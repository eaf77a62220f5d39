(define (problem stretch-1) (:domain stretch) (:objects a b - place)
  (:init (at a)) (:goal (pictured b)))
