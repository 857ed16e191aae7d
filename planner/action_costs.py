"""Action costs Fast Downward reads natively although unified-planning's kind check refuses them.

The classic IPC action-cost domains (PDDL 3.1 ``:action-costs``, IPC 2008 onwards) declare
``(:functions (travel-cost ?a ?b - place) (total-cost))``, give ``(= (travel-cost f1 f2) 13)`` in
the initial state and charge ``(increase (total-cost) (travel-cost ?a ?b))``. unified-planning
reads the function as real-valued and, since not every pair of places has a value, marks the
problem ``UNDEFINED_INITIAL_NUMERIC``; up-fast-downward's declared kind has neither feature,
so the problem would be refused, though Fast Downward's translator plans it as it stands: each
cost is a number or one function term, looked up in the initial state for every ground action it
instantiates (www.fast-downward.org/PddlSupport, "action costs"). :func:`check_integral` decides
when the refusal may be set aside: every cost an integer constant or a term of a static function
whose given values are all non-negative integers. :func:`without_costs` is the cost-free problem
unified-planning's sequential simulator takes, for the plan's explanation.
"""

from __future__ import annotations

from fractions import Fraction

from unified_planning.model import Fluent, FNode, Problem
from unified_planning.model.metrics import MinimizeActionCosts

from domain.errors import UnsupportedPddlError

# Problem features an engine with ``integral_action_costs`` takes once check_integral passed.
ACCEPTED = frozenset({"REAL_NUMBERS_IN_ACTIONS_COST", "UNDEFINED_INITIAL_NUMERIC"})


def cost_metric(problem: Problem) -> MinimizeActionCosts | None:
    """Return the problem's action-cost metric, if it has one."""
    return next((m for m in problem.quality_metrics if isinstance(m, MinimizeActionCosts)), None)


def cost_expressions(metric: MinimizeActionCosts) -> list[FNode]:
    """Return every cost expression of the metric, the default included."""
    costs = list(metric.costs.values())
    return costs if metric.default is None else [*costs, metric.default]


def cost_fluents(problem: Problem) -> frozenset[Fluent]:
    """Return the functions the action costs are terms of."""
    metric = cost_metric(problem)
    if metric is None:
        return frozenset()
    return frozenset(c.fluent() for c in cost_expressions(metric) if c.is_fluent_exp())


def check_integral(problem: Problem, engine: str) -> None:
    """Raise UnsupportedPddlError unless every action cost is a non-negative integer for ``engine``."""
    metric = cost_metric(problem)
    if metric is None:
        raise UnsupportedPddlError(
            "UNDEFINED_INITIAL_NUMERIC",
            f"engine {engine} cannot solve problems with numeric fluents without an initial value",
        )
    values = _given_values(problem, cost_fluents(problem))
    for cost in cost_expressions(metric):
        if cost.is_constant():
            _require_integral(cost.constant_value(), str(cost), engine)
        elif cost.is_fluent_exp():
            for atom, value in values.get(cost.fluent(), []):
                _require_integral(value, atom, engine)
        else:
            raise UnsupportedPddlError(
                "compound action costs",
                f"engine {engine} takes an action cost as a number or one function term, not {cost}",
            )


def without_costs(problem: Problem) -> Problem:
    """Return ``problem`` without its metric and cost functions when they leave values undefined.

    Costs play no part in whether a plan reaches the goal; the sequential simulator refuses a
    problem with undefined numeric values, which only the cost functions have here.
    """
    if "UNDEFINED_INITIAL_NUMERIC" not in problem.kind.features:
        return problem
    dropped = cost_fluents(problem)
    copy = Problem(problem.name, problem.environment)
    defaults = problem.fluents_defaults
    for fluent in problem.fluents:
        if fluent not in dropped:
            copy.add_fluent(fluent, default_initial_value=defaults.get(fluent))
    copy.add_objects(problem.all_objects)
    copy.add_actions(problem.actions)
    for atom, value in problem.explicit_initial_values.items():
        if atom.fluent() not in dropped:
            copy.set_initial_value(atom, value)
    for goal in problem.goals:
        copy.add_goal(goal)
    return copy


def _given_values(problem: Problem, fluents: frozenset[Fluent]) -> dict[Fluent, list[tuple[str, object]]]:
    """Return the initial-state and default values of ``fluents``, each with the atom it is for."""
    given: dict[Fluent, list[tuple[str, object]]] = {f: [] for f in fluents}
    for fluent in fluents:
        default = problem.fluents_defaults.get(fluent)
        if default is not None:
            given[fluent].append((f"the default of {fluent.name}", default.constant_value()))
    for atom, value in problem.explicit_initial_values.items():
        if atom.fluent() in given:
            given[atom.fluent()].append((_atom_text(atom), value.constant_value()))
    return given


def _require_integral(value: object, what: str, engine: str) -> None:
    integral = isinstance(value, int) or (isinstance(value, Fraction) and value.denominator == 1)
    if not integral or value < 0:  # type: ignore[operator]
        raise UnsupportedPddlError(
            "REAL_NUMBERS_IN_ACTIONS_COST",
            f"engine {engine} takes non-negative integer action costs only; {what} is {value}",
        )


def _atom_text(atom: FNode) -> str:
    return "(" + " ".join([atom.fluent().name, *(str(a) for a in atom.args)]) + ")"
