; A grounding bomb: six parameters over 40 objects, 40^6 ground actions before pruning.
(define (domain bomb)
 (:requirements :strips :typing :equality)
 (:types thing)
 (:predicates (p ?a - thing) (linked ?a ?b - thing) (goal-reached))
 (:action blow
  :parameters (?a ?b ?c ?d ?e ?f - thing)
  :precondition (and (p ?a) (p ?b) (p ?c) (p ?d) (p ?e) (p ?f)
                     (not (= ?a ?b)) (not (= ?c ?d)) (not (= ?e ?f)))
  :effect (and (linked ?a ?f) (goal-reached))))
