


(define (problem tsp-1)
(:domain tsp)
(:objects p1 )
(:init
(at p1)
)
(:goal
(and
(visited p1)
)
)
)


