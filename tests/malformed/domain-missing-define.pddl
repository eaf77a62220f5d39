; missing 'define': the file opens with (domain ...) directly
; expect: 3:2: error: expected 'define', found 'domain'
(domain rover
  (:requirements :strips :typing)
  (:types rover waypoint)
  (:predicates (rover_at ?r - rover ?w - waypoint))
  (:action drop_anchor
    :parameters (?r - rover ?w - waypoint)
    :precondition (rover_at ?r ?w)
    :effect (rover_at ?r ?w)))
