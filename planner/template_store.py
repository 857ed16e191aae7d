"""Solved one-fastener templates kept on disk, so that a new process does not solve them again.

The pack planner's templates (``planner/pack_planner.py``) depend only on the domain, the engine
and the signature, never on a run; a cold solve costs tens to hundreds of milliseconds and every
new process (a CLI run, a service worker, a replay) paid them again. A :class:`TemplateStore` is
the planner's template dict backed by a JSON-lines file named by the domain's hash, the engine
and the unified-planning and engine versions: it loads what the file holds and appends each new
template as one line. Lines are appended with one ``write`` on a file opened for appending, so
processes may share a file; a line that does not parse (a torn write, another version's format)
is skipped, never trusted.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Iterator, MutableMapping
from importlib import metadata
from pathlib import Path

from unified_planning.engines import PlanGenerationResultStatus

from domain.ground_action import GroundAction
from domain.state import Fact
from planner.pack_planner import Signature, Template

FORMAT = 1
ENGINE_PACKAGES = {"pyperplan": "up-pyperplan", "fast-downward": "up-fast-downward", "tamer": "up-tamer"}


def default_cache_dir() -> Path:
    """Return ``$UNFASTEN_CACHE_DIR``, else ``$XDG_CACHE_HOME/unfasten``, else ``~/.cache/unfasten``."""
    if os.environ.get("UNFASTEN_CACHE_DIR"):
        return Path(os.environ["UNFASTEN_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "unfasten"


def _version(package: str) -> str:
    try:
        return metadata.version(package)
    except metadata.PackageNotFoundError:
        return "0"


def store_path(domain_text: str, engine: str, directory: Path | None = None) -> Path:
    """Return the file of the templates of this domain text and engine (and their versions)."""
    digest = hashlib.sha256(domain_text.encode("utf-8")).hexdigest()[:16]
    versions = f"up{_version('unified-planning')}-{_version(ENGINE_PACKAGES.get(engine, engine))}"
    return (directory or default_cache_dir()) / f"templates-{digest}-{engine}-{versions}-v{FORMAT}.jsonl"


class TemplateStore(MutableMapping[Signature, Template]):
    """The pack planner's template cache, in memory and appended to a shared file."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self._templates: dict[Signature, Template] = {}
        self.skipped = 0  # lines of the file that did not parse
        if path.exists():
            for line in path.read_text(encoding="utf-8", errors="replace").splitlines():
                entry = _decode(line)
                if entry is None:
                    self.skipped += 1
                else:
                    self._templates[entry[0]] = entry[1]

    def __getitem__(self, signature: Signature) -> Template:
        return self._templates[signature]

    def __setitem__(self, signature: Signature, template: Template) -> None:
        fresh = signature not in self._templates
        self._templates[signature] = template
        if fresh:
            self._append(_encode(signature, template))

    def __delitem__(self, signature: Signature) -> None:
        del self._templates[signature]  # the file keeps it: a later load may have it again

    def __iter__(self) -> Iterator[Signature]:
        return iter(self._templates)

    def __len__(self) -> int:
        return len(self._templates)

    def _append(self, line: str) -> None:
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            fd = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
            try:
                os.write(fd, (line + "\n").encode("utf-8"))
            finally:
                os.close(fd)
        except OSError:
            pass  # a read-only or full cache folder costs speed, never a plan


def _encode(signature: Signature, template: Template) -> str:
    kind, facts = signature
    return json.dumps(
        {
            "kind": kind,
            "facts": sorted(str(f) for f in facts),
            "plan": [[a.name, *a.args] for a in template.plan],
            "status": template.status.name,
            "reason": template.reason,
        },
        separators=(",", ":"),
    )


def _decode(line: str) -> tuple[Signature, Template] | None:
    try:
        row = json.loads(line)
        signature = (str(row["kind"]), frozenset(Fact.parse(f) for f in row["facts"]))
        plan = tuple(GroundAction(str(a[0]), tuple(str(x) for x in a[1:])) for a in row["plan"])
        status = PlanGenerationResultStatus[row["status"]]
        return signature, Template(plan, status, str(row.get("reason", "")))
    except (ValueError, KeyError, TypeError, IndexError):
        return None
