"""Planning from the grounded state with unified-planning, and the replan loop.

Modules: ``engines`` (registry name → unified-planning engine, compilers, time
limit, validation), ``strips_model`` (set-based view of the action schemas),
``problem_builder`` (state → problem; unknown facts → sensing, or to a test by
acting once a sensing action looked twice without deciding), ``pack_planner``
(the decomposed pack planner), ``replan_loop`` (ground → plan → dispatch →
re-ground → compare → replan), ``retry_budget``, ``trace`` and ``step_record``.

Design choice for replan latency (target: median ≤ 10 ms at 64 fasteners, plans
valid and no longer than fast-downward's on the whole pack). One engine call on
the whole pack costs ≈150–700 ms with fast-downward (process start-up and
translation) and grows steeply with pyperplan and tamer, so the loop never
plans the whole pack from scratch:

* The domain serialises the tool (``tool-idle`` / ``committed``): a pack plan
  is a concatenation of one-fastener plans linked only by the tool facts. The
  fastener goals are independent, so each is planned alone.
* Each fastener is abstracted to a signature — its facts and those of the
  obstacles over it under canonical names, plus the tool facts reached after the
  fasteners before it. A template cache maps signatures to plans validated by
  unified-planning's validator; a replan is mostly dictionary look-ups, and a
  new signature costs one small engine call (tens of ms), made once per run.
* Grounding and the domain are parsed once (``DomainModel``); the composed plan
  is checked step by step against the full grounded state with the STRIPS model,
  so a composition error is never dispatched.
* Ordering (busy fastener first, then the mounted tool's group) gives one tool
  change per group, which is what makes the composed plan as short as
  fast-downward's whole-pack plan.

``PackPlanner(monolithic=True)`` plans the whole pack in one call instead; the
planner benchmark runs it as the baseline in the same process.
"""
