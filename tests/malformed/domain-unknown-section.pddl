; a misspelt section keyword (:predicate for :predicates)
; expect: 6:4: error: expected domain section, found ':predicate'
(define (domain rover)
  (:requirements :strips :typing)
  (:types rover waypoint)
  (:predicate
    (rover_at ?r - rover ?w - waypoint)
    (can_traverse ?r - rover ?from - waypoint ?to - waypoint))
  (:action navigate
    :parameters (?r - rover ?from - waypoint ?to - waypoint)
    :precondition (and (rover_at ?r ?from) (can_traverse ?r ?from ?to))
    :effect (and (not (rover_at ?r ?from)) (rover_at ?r ?to))))
