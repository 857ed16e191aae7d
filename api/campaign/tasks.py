"""A campaign's tasks: (scenario, seed, grounding) triples, keyed by the scenario's content hash.

A task carries its scenario as JSON, so a worker on another machine needs no scenario file; the key
is the same wherever the task is built, which is what lets a rerun skip what is already stored.
The key holds the weights the grounding decides with too: a run with a promoted model is another
run of the same pack and seed (docs/campaigns.md, Before and after).
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from sim.pack_generator import PackRecipe, generate_pack
from sim.scenario import Scenario, load_scenario


@dataclass(frozen=True)
class CampaignTask:
    """One run of a campaign: a scenario (as JSON), its content hash, a seed and the groundings."""

    scenario_name: str
    scenario_json: str
    scenario_hash: str
    seed: int
    grounding: str
    fasteners: int = 0  # how many the scenario has: the runner starts the largest tasks first
    # a folder the worker writes the run's trace and record into (for learning from runs,
    # docs/learning.md); not part of the key: where a run is kept does not change the run
    records: str = ""
    # the weights the grounding decides with (api/run_header.py models_fingerprint); '' for rules
    models: str = ""

    @property
    def record_name(self) -> str:
        """Return the trace file's name: scenario, seed, groundings and the key's head."""
        return f"{self.scenario_name}-seed{self.seed}-{self.grounding}-{self.key[:8]}.json"

    @property
    def key(self) -> str:
        """Return the task's identity in the store: sha256 of content hash, seed, grounding, models."""
        return task_key(self.scenario_hash, self.seed, self.grounding, self.models)

    def scenario(self) -> Scenario:
        """Rebuild the validated scenario."""
        return Scenario.model_validate_json(self.scenario_json)


def task_key(scenario_hash: str, seed: int, grounding: str, models: str = "") -> str:
    """Return the store key of a (scenario content, seed, grounding) triple run with ``models``.

    Rule groundings (no models) keep the key they had before models were part of it.
    """
    text = f"{scenario_hash}:{seed}:{grounding}" + (f":{models}" if models else "")
    return hashlib.sha256(text.encode()).hexdigest()[:40]


def scenario_hash(scenario: Scenario) -> str:
    """Return the sha256 of the scenario's validated content (not of its file's formatting)."""
    return hashlib.sha256(scenario.model_dump_json().encode()).hexdigest()


def tasks_for(
    scenarios: Iterable[Scenario], seeds: Sequence[int], grounding: str, records: str = ""
) -> list[CampaignTask]:
    """Return one task per scenario and seed, scenario-major (``records``: where runs are kept).

    Each task names the weights its grounding decides with now (the promoted versions).
    """
    from api.run_header import models_fingerprint  # the predicates load only when tasks are made

    models = models_fingerprint(grounding)
    tasks = []
    for scenario in scenarios:
        text, digest = scenario.model_dump_json(), scenario_hash(scenario)
        count = len(scenario.fasteners)
        tasks += [
            CampaignTask(scenario.name, text, digest, seed, grounding, count, records, models)
            for seed in seeds
        ]
    return tasks


def named_scenarios(names_or_paths: Sequence[str]) -> list[Scenario]:
    """Load library scenarios by name or scenario files by path (``ScenarioError`` / ``UnknownNameError``)."""
    return [load_scenario(name) for name in names_or_paths]


def generated_scenarios(count: int, family_seed: int, recipe: PackRecipe | None = None) -> list[Scenario]:
    """Return packs 0…count−1 of the generated family ``family_seed``."""
    return [generate_pack(family_seed, index, recipe) for index in range(count)]


def seed_range(count: int, first: int = 0) -> list[int]:
    """Return ``count`` consecutive seeds from ``first``."""
    return list(range(first, first + count))
