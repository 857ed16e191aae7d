"""The model card shipped beside every set of weights: what made it and how well it does.

A card is JSON (``predicates/weights/<name>.json``): the data recipe and its seed, so that
``unfasten train <name>`` reproduces the weights; the model's size; its metrics on its own
held-out split (accuracy, per-class recall, ECE, the calibration temperature); how long training
took. Loading code reads the version and the temperature from it. A version trained from recorded
runs also names its parent version and the run data it learned from (:class:`RunData`,
docs/learning.md); cards without it read and write as before.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field

WEIGHTS_DIR = Path(__file__).resolve().parent / "weights"


class DataRecipe(BaseModel):
    """How the labelled data was generated: by which simulator procedure, how many, which seed."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    generator: str
    samples: int
    seed: int
    randomisation: dict[str, Any] = Field(default_factory=dict)
    split: dict[str, float] = Field(default_factory=lambda: {"train": 0.7, "validation": 0.15, "test": 0.15})


class RunData(BaseModel):
    """The recorded runs a version learned from: which, how many samples, labelled how."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    parent: str  # the version it was trained beside (and compared with)
    sources: list[str]  # the record files, each with its sha256 prefix
    records: int
    samples: int  # labelled run samples merged with the synthetic set
    labels: dict[str, int]  # samples per class
    label_sources: dict[str, int]  # samples per labelling ("next-event", "sim-truth")
    skipped: dict[str, int]  # evidence left unlabelled, per reason
    synthetic: int  # synthetic samples of the recipe merged in
    run_weight: int = 1  # how often each run sample is repeated in the training split


class ModelCard(BaseModel):
    """Everything a reader of the weights needs: recipe, size, metrics, calibration, cost."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    name: str
    version: str
    task: str
    classes: list[str]
    inputs: str
    architecture: str
    parameters: int
    weights_file: str
    weights_bytes: int
    recipe: DataRecipe
    temperature: float
    metrics: dict[str, float]
    per_class_recall: dict[str, float]
    training_seconds: float
    command: str
    runs: RunData | None = None  # set on versions trained from recorded runs

    def write(self, directory: Path = WEIGHTS_DIR) -> Path:
        """Write the card as ``<name>.json`` in ``directory``; return its path."""
        path = directory / f"{self.name}.json"
        data = self.model_dump(exclude={"runs"} if self.runs is None else set())
        path.write_text(json.dumps(data, indent=2, sort_keys=True) + "\n", encoding="utf-8")
        return path

    @classmethod
    def read(cls, name: str, directory: Path = WEIGHTS_DIR) -> ModelCard:
        """Read the card of model ``name``."""
        return cls.model_validate_json((directory / f"{name}.json").read_text(encoding="utf-8"))
