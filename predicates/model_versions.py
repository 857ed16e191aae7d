"""Every version a model ever had, which one is promoted, and how to roll back (docs/learning.md).

The promoted version is what the loaders read: the current files ``<weights>/<name>.json`` and
``<name>.pt`` (so every loader, bench and run header reads the shipped layout unchanged). The
versions sit beside them, one folder per version, each a self-contained weights folder that a
loader can be pointed at::

    predicates/weights/
      contact-state.json, contact-state.pt      the promoted version (what runs load)
      versions/contact-state/
        catalogue.json                          versions, decisions, promotion history
        v1/contact-state.json, contact-state.pt the shipped version, archived before the first new one
        v2/contact-state.json, contact-state.pt, promotion.json

Promoting or rolling back copies a version's two files over the current ones (each written to a
temporary file first, then renamed). Current files that match no version (``unfasten train``
wrote them) are archived as a new version before anything else happens, so nothing is lost.
Only versions that were promoted before can be rolled back to: a refused candidate never loads.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
from dataclasses import asdict, dataclass, field, replace
from datetime import UTC, datetime
from enum import StrEnum
from pathlib import Path
from typing import Any

from domain.errors import UnknownNameError, lookup
from predicates.model_card import WEIGHTS_DIR, ModelCard

VERSIONS = "versions"
CATALOGUE = "catalogue.json"
REPORT = "promotion.json"


class Decision(StrEnum):
    """What became of a version."""

    SHIPPED = "shipped"  # the weights the repository shipped, archived as they were
    OUTSIDE = "trained-outside"  # current files written by ``unfasten train``, archived when found
    CANDIDATE = "candidate"  # trained, not judged yet
    ACCEPTED = "accepted"  # passed the promotion gate
    REFUSED = "refused"  # failed the promotion gate (the report says why)


@dataclass(frozen=True)
class Version:
    """One stored version: its label (v1, v2, …), its card's version, what made it and its fate."""

    label: str
    card_version: str
    weights_sha256: str
    decision: Decision
    created: str
    parent: str | None = None
    note: str = ""

    @property
    def number(self) -> int:
        """Return N of the label vN."""
        return int(self.label.removeprefix("v"))


@dataclass(frozen=True)
class Event:
    """One change of the promoted version (or a refusal), with the reason."""

    at: str
    event: str  # "archived", "promoted", "refused", "rolled-back"
    version: str
    previous: str | None = None
    why: str = ""


@dataclass
class Catalogue:
    """The versions of one model and the history of its promotions."""

    model: str
    promoted: str | None = None
    versions: list[Version] = field(default_factory=list)
    history: list[Event] = field(default_factory=list)

    def to_json(self) -> dict[str, Any]:
        """Return the catalogue as JSON-ready data."""
        return {
            "model": self.model,
            "promoted": self.promoted,
            "versions": [asdict(v) for v in self.versions],
            "history": [asdict(e) for e in self.history],
        }

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> Catalogue:
        """Return the catalogue read back from :meth:`to_json`'s data."""
        versions = [Version(**{**v, "decision": Decision(v["decision"])}) for v in data.get("versions", [])]
        history = [Event(**e) for e in data.get("history", [])]
        return cls(str(data["model"]), data.get("promoted"), versions, history)


def sha256_of(path: Path) -> str:
    """Return the hex sha256 of a file."""
    return hashlib.sha256(path.read_bytes()).hexdigest()


def now() -> str:
    """Return the current UTC time, ISO 8601 to the second."""
    return datetime.now(UTC).isoformat(timespec="seconds")


class ModelVersions:
    """The version folders and catalogue of model ``name`` in ``weights_dir``."""

    def __init__(self, name: str, weights_dir: Path = WEIGHTS_DIR) -> None:
        self.name = name
        self.weights_dir = weights_dir
        self.root = weights_dir / VERSIONS / name

    # reading
    def catalogue(self) -> Catalogue:
        """Return the catalogue as stored (empty when the model has no versions yet)."""
        path = self.root / CATALOGUE
        if not path.exists():
            return Catalogue(self.name)
        return Catalogue.from_json(json.loads(path.read_text(encoding="utf-8")))

    def current_card(self) -> ModelCard:
        """Return the card of the current (promoted) files."""
        return ModelCard.read(self.name, self.weights_dir)

    def current_label(self) -> str | None:
        """Return the label of the version the current files are, None if they are none of them."""
        card = self.current_card()
        digest = sha256_of(self.weights_dir / card.weights_file)
        return next((v.label for v in self.catalogue().versions if v.weights_sha256 == digest), None)

    def directory(self, label: str) -> Path:
        """Return the weights folder of version ``label`` (a loader's ``directory``)."""
        self.version(label)
        return self.root / label

    def version(self, label: str) -> Version:
        """Return version ``label``; an unknown label raises with the closest ones."""
        versions = {v.label: v for v in self.catalogue().versions}
        return lookup(versions, label, f"version of {self.name}")

    def card(self, label: str) -> ModelCard:
        """Return the model card of version ``label``."""
        return ModelCard.read(self.name, self.directory(label))

    # writing
    def sync(self) -> Catalogue:
        """Archive current files that match no version (the shipped ones as v1); return the catalogue."""
        catalogue = self.catalogue()
        card = self.current_card()
        digest = sha256_of(self.weights_dir / card.weights_file)
        if any(v.weights_sha256 == digest for v in catalogue.versions):
            return catalogue
        decision = Decision.OUTSIDE if catalogue.versions else Decision.SHIPPED
        label = self._next_label(catalogue)
        self._write_version(label, card, (self.weights_dir / card.weights_file).read_bytes())
        note = "the shipped weights" if decision is Decision.SHIPPED else "current files from unfasten train"
        version = Version(label, card.version, digest, decision, now(), catalogue.promoted, note)
        catalogue.versions.append(version)
        catalogue.history.append(Event(now(), "archived", label, catalogue.promoted, note))
        catalogue.promoted = label
        self._save(catalogue)
        return catalogue

    def next_label(self) -> str:
        """Return the label the next added version gets (after :meth:`sync`)."""
        return self._next_label(self.sync())

    def add(self, card: ModelCard, weights: bytes, parent: str | None, note: str = "") -> Version:
        """Store a new candidate version (weights and card); it loads nowhere until promoted."""
        catalogue = self.sync()
        label = self._next_label(catalogue)
        self._write_version(label, card, weights)
        digest = hashlib.sha256(weights).hexdigest()
        version = Version(label, card.version, digest, Decision.CANDIDATE, now(), parent, note)
        catalogue.versions.append(version)
        self._save(catalogue)
        return version

    def judge(self, label: str, accepted: bool, why: str, report: dict[str, Any] | None = None) -> None:
        """Record the promotion gate's decision on version ``label`` (and its report beside it)."""
        catalogue = self.sync()
        decision = Decision.ACCEPTED if accepted else Decision.REFUSED
        catalogue.versions = [
            replace(v, decision=decision) if v.label == label else v for v in catalogue.versions
        ]
        if not accepted:
            catalogue.history.append(Event(now(), "refused", label, catalogue.promoted, why))
        self._save(catalogue)
        if report is not None:
            text = json.dumps(report, indent=2, sort_keys=True) + "\n"
            (self.directory(label) / REPORT).write_text(text, encoding="utf-8")

    def promote(self, label: str, why: str, event: str = "promoted") -> Event:
        """Make version ``label`` the one every loader reads; return the history entry."""
        catalogue = self.sync()
        version = self.version(label)
        if event == "promoted" and version.decision is not Decision.ACCEPTED:  # refused, or never judged
            raise UnknownNameError(f"accepted version of {self.name}", label, self._labels(Decision.ACCEPTED))
        self._install(label)
        entry = Event(now(), event, label, catalogue.promoted, why)
        catalogue.promoted = label
        catalogue.history.append(entry)
        self._save(catalogue)
        return entry

    def rollback(self, label: str | None = None) -> Event:
        """Promote ``label`` again (default: the version promoted before the current one in the chain)."""
        catalogue = self.sync()
        chain = self.promotion_chain(catalogue)
        earlier = self.rollback_targets(catalogue)
        if label is None and catalogue.promoted in chain[1:]:
            label = chain[chain.index(catalogue.promoted) - 1]
        if label is None:
            kind = f"version of {self.name} promoted before {catalogue.promoted}"
            raise UnknownNameError(kind, "previous", earlier)
        if label not in earlier:
            raise UnknownNameError(f"earlier promoted version of {self.name}", label, earlier)
        return self.promote(label, f"rollback from {catalogue.promoted}", event="rolled-back")

    @staticmethod
    def promotion_chain(catalogue: Catalogue) -> list[str]:
        """Return the versions in the order they were first promoted (archived current files count)."""
        chain: list[str] = []
        for entry in catalogue.history:
            if entry.event in ("archived", "promoted") and entry.version not in chain:
                chain.append(entry.version)
        return chain

    def rollback_targets(self, catalogue: Catalogue | None = None) -> list[str]:
        """Return the versions that may be promoted again: every one promoted once, but the current."""
        catalogue = catalogue or self.catalogue()
        return [label for label in self.promotion_chain(catalogue) if label != catalogue.promoted]

    # helpers
    def _labels(self, decision: Decision) -> list[str]:
        return [v.label for v in self.catalogue().versions if v.decision is decision]

    @staticmethod
    def _next_label(catalogue: Catalogue) -> str:
        return f"v{max((v.number for v in catalogue.versions), default=0) + 1}"

    def _write_version(self, label: str, card: ModelCard, weights: bytes) -> None:
        folder = self.root / label
        folder.mkdir(parents=True, exist_ok=True)
        stored = card.model_copy(update={"weights_file": f"{self.name}.pt", "weights_bytes": len(weights)})
        (folder / stored.weights_file).write_bytes(weights)
        stored.write(folder)

    def _install(self, label: str) -> None:
        """Copy version ``label``'s weights and card over the current files (rename: never half-written)."""
        folder = self.root / label
        card = ModelCard.read(self.name, folder)
        pairs = ((folder / card.weights_file, self.weights_dir / f"{self.name}.pt"),
                 (folder / f"{self.name}.json", self.weights_dir / f"{self.name}.json"))
        staged = []
        for source, target in pairs:
            temporary = target.with_name(target.name + ".tmp")
            shutil.copyfile(source, temporary)
            staged.append((temporary, target))
        for temporary, target in staged:
            os.replace(temporary, target)

    def _save(self, catalogue: Catalogue) -> None:
        self.root.mkdir(parents=True, exist_ok=True)
        path = self.root / CATALOGUE
        temporary = path.with_name(CATALOGUE + ".tmp")
        temporary.write_text(json.dumps(catalogue.to_json(), indent=2) + "\n", encoding="utf-8")
        os.replace(temporary, path)


def catalogued_models(weights_dir: Path = WEIGHTS_DIR) -> list[str]:
    """Return the models with current files in ``weights_dir`` (cards named ``<name>.json``)."""
    return sorted(p.stem for p in weights_dir.glob("*.json"))
