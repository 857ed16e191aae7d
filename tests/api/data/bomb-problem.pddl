(define (problem bomb-40) (:domain bomb)
 (:objects o0 o1 o2 o3 o4 o5 o6 o7 o8 o9 o10 o11 o12 o13 o14 o15 o16 o17 o18 o19 o20 o21 o22 o23 o24 o25 o26 o27 o28 o29 o30 o31 o32 o33 o34 o35 o36 o37 o38 o39 - thing)
 (:init (p o0) (p o1) (p o2) (p o3) (p o4) (p o5) (p o6) (p o7) (p o8) (p o9) (p o10) (p o11) (p o12) (p o13) (p o14) (p o15) (p o16) (p o17) (p o18) (p o19) (p o20) (p o21) (p o22) (p o23) (p o24) (p o25) (p o26) (p o27) (p o28) (p o29) (p o30) (p o31) (p o32) (p o33) (p o34) (p o35) (p o36) (p o37) (p o38) (p o39))
 (:goal (and (goal-reached) (linked o0 o39))))
