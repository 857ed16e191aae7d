"""Lossless JSON form of the domain values a run record keeps: observations, outcomes, evidence.

A record must replay bit for bit, so floats keep their ``repr`` (JSON round-trips a Python float
exactly), tuples stay tuples and ``bytes`` (camera crops) travel as base64. Only the types of
:data:`RECORD_TYPES` are ever built from a record, so a hostile file cannot construct anything
else; a bad entry raises :class:`~domain.errors.RecordError` naming its path in the record.
Telemetry is not recorded here (the trace has it), because no grounding reads it.
"""

from __future__ import annotations

import base64
import dataclasses
from collections.abc import Mapping
from enum import Enum
from typing import Any

from domain.errors import RecordError
from domain.evidence import ApproachEvidence, BumpEvidence, ClearanceEvidence, ContactEvidence
from domain.geometry import Pose
from domain.observation import ContactState, FastenerKind, FastenerReading, Fault, Observation, ToolReading
from domain.outcome import Outcome, OutcomeStatus, Telemetry
from domain.robot_backend import ToolName

#: Every dataclass a record may hold, by the name it is written under.
RECORD_TYPES: dict[str, type[Any]] = {
    "Observation": Observation,
    "FastenerReading": FastenerReading,
    "ToolReading": ToolReading,
    "Outcome": Outcome,
    "Pose": Pose,
    "ContactEvidence": ContactEvidence,
    "ClearanceEvidence": ClearanceEvidence,
    "ApproachEvidence": ApproachEvidence,
    "BumpEvidence": BumpEvidence,
}
#: Every enumeration a record may hold, by name.
RECORD_ENUMS: dict[str, type[Enum]] = {
    "FastenerKind": FastenerKind,
    "Fault": Fault,
    "ToolName": ToolName,
    "OutcomeStatus": OutcomeStatus,
    "ContactState": ContactState,
}
_SKIPPED = frozenset({"telemetry"})


def encode(value: object) -> object:
    """Return the JSON-ready form of a domain value (dataclasses of :data:`RECORD_TYPES` and plain data)."""
    if isinstance(value, Enum):  # before str: the domain's enumerations are StrEnums
        return {"$enum": type(value).__name__, "value": value.value}
    if value is None or isinstance(value, bool | int | float | str):
        return value
    if isinstance(value, bytes):
        return {"$bytes": base64.b64encode(value).decode("ascii")}
    if isinstance(value, tuple | list):
        return [encode(v) for v in value]
    if isinstance(value, Mapping):
        return {"$map": [[encode(k), encode(v)] for k, v in value.items()]}
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        name = type(value).__name__
        if RECORD_TYPES.get(name) is not type(value):
            raise RecordError(f"{name} is not a type a run record holds")
        fields = {
            f.name: encode(getattr(value, f.name))
            for f in dataclasses.fields(value)
            if f.name not in _SKIPPED
        }
        return {"$type": name, **fields}
    raise RecordError(f"a run record cannot hold a {type(value).__name__}")


def decode(data: object, where: str = "record") -> Any:
    """Rebuild a value written by :func:`encode`; ``where`` names its place in the record for errors."""
    if data is None or isinstance(data, bool | int | float | str):
        return data
    if isinstance(data, list):
        return tuple(decode(v, f"{where}[{i}]") for i, v in enumerate(data))
    if not isinstance(data, dict):
        raise RecordError(f"{where}: unexpected {type(data).__name__}")
    try:
        if "$enum" in data:
            return RECORD_ENUMS[data["$enum"]](data["value"])
        if "$bytes" in data:
            return base64.b64decode(data["$bytes"], validate=True)
        if "$map" in data:
            return {decode(k, where): decode(v, f"{where}.{k}") for k, v in data["$map"]}
        name = data["$type"]
        cls = RECORD_TYPES[name]
    except (KeyError, ValueError, TypeError) as exc:
        raise RecordError(f"{where}: unreadable entry ({exc!r})") from exc
    fields = {k: decode(v, f"{where}.{k}") for k, v in data.items() if k != "$type"}
    if name == "Outcome":
        fields["telemetry"] = Telemetry()
    try:
        return cls(**fields)
    except (TypeError, ValueError) as exc:
        raise RecordError(f"{where}: a {name} that does not fit its fields ({exc})") from exc
