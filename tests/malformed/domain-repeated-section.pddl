; repeated: a second :predicates section
; expect: 5:4: error: given twice, found ':predicates'
(define (domain rover)
  (:requirements :typing) (:types rover waypoint) (:predicates (rover_at ?r - rover ?w - waypoint))
  (:predicates (have_image ?r - rover)))
