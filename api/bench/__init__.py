"""Every benchmark of the project, measured in one process and reported as :class:`BenchRow` lists.

Modules: ``bench_row`` (the one row type), ``report`` (rows → rich table or ``--json``),
``percentile``; one module per bench: ``planner`` (per-replan latency against a monolithic
fast-downward baseline), ``sim`` (physics and camera speed), ``api_service`` (plan requests over
loopback, with ``server_process`` and ``loopback_client``), ``skills`` (locate and insert trials
from ``skill_trials``) and ``pack`` (library scenarios through the loop). ``reference_unfastening``
is the truth-aimed unfastening that the sim bench and the sim tests drive.

Importing this package is cheap; the bench modules import the planner, the simulator and the
service, so ``api.commands.bench`` imports them inside its commands.
"""
