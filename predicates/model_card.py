"""The model card shipped beside every set of weights: what made it and how well it does.

A card is JSON (``predicates/weights/<name>.json``): the data recipe and its seed, so that
``unfasten train <name>`` reproduces the weights; the model's size; its metrics on its own
held-out split (accuracy, per-class recall, ECE, the calibration temperature); how long training
took. Loading code reads the version and the temperature from it.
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

    def write(self, directory: Path = WEIGHTS_DIR) -> Path:
        """Write the card as ``<name>.json`` in ``directory``; return its path."""
        path = directory / f"{self.name}.json"
        path.write_text(json.dumps(self.model_dump(), indent=2, sort_keys=True) + "\n", encoding="utf-8")
        return path

    @classmethod
    def read(cls, name: str, directory: Path = WEIGHTS_DIR) -> ModelCard:
        """Read the card of model ``name``."""
        return cls.model_validate_json((directory / f"{name}.json").read_text(encoding="utf-8"))
