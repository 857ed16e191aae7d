"""The configuration a run records in its header, so that a replay knows what made its decisions.

The domain file's hash, the grounding mode with every shipped model's name and version and every
predicate's threshold (and its false answers' where it differs), the loop's engine, step limit and
retry budgets, and the scenario itself (its validated form, so that a physics replay can rebuild
the world).
"""

from __future__ import annotations

import dataclasses
import hashlib
from typing import Any

from domain import domain_text
from planner.replan_loop import LoopConfig
from planner.retry_budget import RetryBudget
from predicates.grounding import SOLO
from predicates.model_card import WEIGHTS_DIR, ModelCard
from sim.scenario import Scenario


def domain_hash(text: str | None = None) -> str:
    """Return the sha256 of the PDDL domain text (the shipped one by default)."""
    return hashlib.sha256((text if text is not None else domain_text()).encode("utf-8")).hexdigest()


def shipped_models() -> dict[str, str]:
    """Return every shipped model's name and version, from the cards in ``predicates/weights``."""
    names = sorted(p.stem for p in WEIGHTS_DIR.glob("*.json"))
    return {name: ModelCard.read(name).version for name in names}


def run_header(
    scenario: Scenario,
    grounding: str,
    thresholds: dict[str, float],
    config: LoopConfig,
    false_thresholds: dict[str, float] | None = None,
) -> dict[str, Any]:
    """Return the header of a run's record."""
    return {
        "scenario": scenario.name,
        "seed": config.seed,
        "scenario_spec": scenario.model_dump(mode="json"),
        "domain_sha256": domain_hash(),
        "grounding": grounding,
        "models": shipped_models() if grounding.removesuffix(SOLO) == "neural" else {},
        "model_versions": model_versions() if grounding.removesuffix(SOLO) == "neural" else {},
        "cross_validation": not grounding.endswith(SOLO),
        "thresholds": dict(thresholds),
        "false_thresholds": dict(false_thresholds or {}),
        "engine": config.engine,
        "max_steps": config.max_steps,
        "time_limit": config.time_limit,
        "budget": {
            "per_action": dict(config.budget.per_action),
            "per_fastener": config.budget.per_fastener,
            "repeat_limit": config.budget.repeat_limit,
        },
        "monolithic": config.monolithic,
    }


def loop_config(header: dict[str, Any]) -> LoopConfig:
    """Return the loop configuration a header recorded."""
    budget = header.get("budget") or {}
    return dataclasses.replace(
        LoopConfig(),
        engine=str(header.get("engine") or LoopConfig.engine),
        time_limit=header.get("time_limit"),
        max_steps=int(header.get("max_steps") or LoopConfig.max_steps),
        budget=RetryBudget(**budget) if budget else RetryBudget(),
        monolithic=bool(header.get("monolithic", False)),
        scenario=str(header.get("scenario", "")),
        seed=int(header.get("seed", 0)),
    )


def models_fingerprint(grounding: str) -> str:
    """Return the weights a grounding mode decides with, as ``name=sha256-prefix`` pairs ('' for rules).

    A campaign keys its tasks by it (``api/campaign/tasks.py``): after a learning round promotes a
    model (docs/learning.md), the same packs and seeds are new tasks, not ones already done.
    """
    if grounding.removesuffix(SOLO) != "neural":
        return ""
    return ",".join(f"{name}={v['weights_sha256']}" for name, v in model_versions().items())


def model_versions() -> dict[str, dict[str, str | None]]:
    """Return per shipped model the card's version, its catalogue label and the weights' sha256 prefix.

    The label (v1, v2, …) is the promoted version's in ``predicates/weights/versions`` (docs/learning.md),
    None when the current files are not catalogued yet; the digest names the weights whatever their card says.
    """
    from predicates.model_versions import ModelVersions, sha256_of

    out: dict[str, dict[str, str | None]] = {}
    for name in sorted(p.stem for p in WEIGHTS_DIR.glob("*.json")):
        versions = ModelVersions(name)
        card = versions.current_card()
        digest = sha256_of(WEIGHTS_DIR / card.weights_file)
        label = versions.current_label()
        out[name] = {"card": card.version, "catalogue": label, "weights_sha256": digest[:16]}
    return out
