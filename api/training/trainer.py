"""The explicit registry of trainers behind ``unfasten train``: model name → how to train it.

Each entry names the module and function that train one model, so that the CLI imports torch and
the simulator only when a model is trained. A trainer takes the number of samples, the seed of the
data recipe and a progress printer, writes ``predicates/weights/<name>.*`` and returns its card.
A model that also learns from recorded runs names its :class:`~api.training.run_learning.RunLearner`
(``unfasten train NAME --from-runs DIR``, docs/learning.md).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from domain.errors import UnknownNameError

Progress = Callable[[str], None]


@dataclass(frozen=True)
class Trainer:
    """One model's training: what it grounds, its default recipe size, where its code is."""

    name: str
    predicates: tuple[str, ...]  # the PDDL predicates the model grounds
    description: str
    default_samples: int
    default_seed: int
    entry: str  # "module:function" taking (samples, seed, out_dir, progress) and returning a ModelCard
    from_runs: str | None = None  # "module:object", its RunLearner; None: it does not learn from runs yet

    def run(self, samples: int, seed: int, out_dir: Path | None, progress: Progress) -> object:
        """Import the training code and run it; return the model card it wrote."""
        module, function = self.entry.split(":")
        train = getattr(importlib.import_module(module), function)
        return train(samples, seed, out_dir, progress)

    def learner(self) -> object:
        """Import and return the model's run learner; a model without one raises with those that have one."""
        if self.from_runs is None:
            raise UnknownNameError("model that learns from runs", self.name, learners())
        module, name = self.from_runs.split(":")
        return getattr(importlib.import_module(module), name)


TRAINERS: dict[str, Trainer] = {
    "contact-state": Trainer(
        name="contact-state",
        predicates=("clamped", "part-clamped", "lost"),
        description="sleeve contact state (success / part / lost) from the probe evidence and force window",
        default_samples=1600,
        default_seed=0,
        entry="api.training.contact_state:train_contact_state",
        from_runs="api.training.contact_runs:LEARNER",
    ),
    "target-clear": Trainer(
        name="target-clear",
        predicates=("target-clear", "obstructs"),
        description="is something (cable, foam) over the fastener head, from the RGB-D crop around it",
        default_samples=6000,
        default_seed=0,
        entry="api.training.target_clear:train_target_clear",
        from_runs="api.training.clearance_runs:LEARNER",
    ),
    "fastener-detector": Trainer(
        name="fastener-detector",
        predicates=(),  # judged inside locate and mate; their readings ground ``located``
        description="screw heads and nuts (centre, box, kind) in the eye-in-hand RGB-D frame, for locate",
        default_samples=4000,
        default_seed=0,
        entry="api.training.fastener_detector:train_fastener_detector",
    ),
    "thread-state": Trainer(
        name="thread-state",
        predicates=(),  # judged inside unfasten; its fault reading grounds ``needs-person``
        description="thread state during unfasten (turning / seized / stripped / cross-threaded / free) "
        "from the spindle torque, angle and axial travel series",
        default_samples=1200,  # turn-off runs (each gives ~25 labelled prefixes)
        default_seed=0,
        entry="api.training.thread_state:train_thread_state",
    ),
}


def trainer_for(name: str) -> Trainer:
    """Return the trainer of a model name or of a PDDL predicate it grounds, with "did you mean"."""
    if name in TRAINERS:
        return TRAINERS[name]
    for trainer in TRAINERS.values():
        if name in trainer.predicates:
            return trainer
    names = list(TRAINERS) + [p for t in TRAINERS.values() for p in t.predicates]
    raise UnknownNameError("model or predicate", name, names)


def learners() -> list[str]:
    """Return the models that learn from recorded runs."""
    return [name for name, trainer in TRAINERS.items() if trainer.from_runs is not None]
