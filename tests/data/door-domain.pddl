;; The handle springs back unless the door is open by the time it is released: the push must run
;; inside the turn, and the turn can only end after the push. Both depend on each other.
(define (domain door) (:requirements :typing :durative-actions)
  (:types door)
  (:predicates (turned ?d - door) (open ?d - door) (through ?d - door))
  (:durative-action turn_handle :parameters (?d - door) :duration (= ?duration 3)
    :condition (at end (open ?d))
    :effect (and (at start (turned ?d)) (at end (not (turned ?d)))))
  (:durative-action push_door :parameters (?d - door) :duration (= ?duration 1)
    :condition (over all (turned ?d))
    :effect (at end (open ?d)))
  (:durative-action walk_through :parameters (?d - door) :duration (= ?duration 2)
    :condition (at start (open ?d))
    :effect (at end (through ?d))))
