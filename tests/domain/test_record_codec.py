import dataclasses
import json
import typing
from enum import Enum

import pytest

from domain.errors import RecordError
from domain.geometry import Pose
from domain.observation import ContactState, FastenerKind, FastenerReading, Fault, Observation, ToolReading
from domain.outcome import Outcome, OutcomeStatus, Telemetry
from domain.record_codec import RECORD_ENUMS, RECORD_TYPES, decode, encode
from domain.robot_backend import ToolName
from sim.doubles.scripted_cell import clearance_crop, probe_evidence


def full_reading():
    return FastenerReading(
        "s1",
        FastenerKind.SCREW,
        "M10",
        pose=Pose((0.1, 0.2, 0.30000000000000004), (0.0, 0.0, 0.3826834323650898, 0.9238795325112867)),
        pose_std_mm=0.17,
        obstacle_probs={"cable1": 0.9},
        clearance_evidence=clearance_crop(True),
        contact_evidence=dataclasses.replace(
            probe_evidence(ContactState.PART, sure=True), window_fz=(9.87654321, 10.1), window_fx=(0.1, -0.2)
        ),
        fault=Fault.SEIZED,
        fault_reason="seized: at the limit",
    )


def roundtrip(value):
    return decode(json.loads(json.dumps(encode(value))))


def test_observations_and_outcomes_come_back_equal_bit_for_bit():
    reading = full_reading()
    obs = Observation({"s1": reading}, ToolReading(ToolName.GRIPPER, "s1", 0.93), ("cable1",), 12.5)
    outcome = Outcome(
        OutcomeStatus.FAULT, "why", (reading,), ToolReading(ToolName.NUT_RUNNER), ("cable1",), sim_seconds=3.5
    )
    assert roundtrip(obs) == obs
    back = roundtrip(outcome)
    assert back == outcome and back.readings[0].clearance_evidence.height == reading.clearance_evidence.height
    assert back.readings[0].contact_evidence.window_fz == (9.87654321, 10.1)


def test_telemetry_is_left_to_the_trace():
    outcome = Outcome(OutcomeStatus.SUCCEEDED, telemetry=Telemetry({"fz": (1.0, 2.0)}))
    assert "telemetry" not in json.dumps(encode(outcome))
    assert roundtrip(outcome).telemetry == Telemetry()


def _reachable(cls, seen):
    for hint in typing.get_type_hints(cls).values():
        for t in _flatten(hint):
            if dataclasses.is_dataclass(t) and t not in seen:
                seen.add(t)
                _reachable(t, seen)
            elif isinstance(t, type) and issubclass(t, Enum):
                seen.add(t)
    return seen


def _flatten(hint):
    args = typing.get_args(hint)
    if not args:
        return [hint]
    return [x for a in args for x in _flatten(a)]


def test_every_type_an_outcome_or_observation_can_hold_is_registered():
    # a new field of a new type must be registered, or records of it would not replay
    reachable = _reachable(Outcome, {Outcome}) | _reachable(Observation, {Observation})
    for t in reachable:
        if t is Telemetry:
            continue
        registry = RECORD_ENUMS if issubclass(t, Enum) else RECORD_TYPES
        assert registry.get(t.__name__) is t, f"{t.__name__} is not in the record codec's registries"


@pytest.mark.parametrize(
    "data, message",
    [
        ({"$type": "Popen", "args": ["rm"]}, "unreadable entry"),
        ({"$type": "Pose", "position": [0, 0, 0], "colour": 1}, "does not fit its fields"),
        ({"$enum": "Fault", "value": "melted"}, "unreadable entry"),
        ({"$bytes": "***"}, "unreadable entry"),
        ([1, {"x": 2}], r"record\[1\]"),
    ],
)
def test_a_hostile_or_broken_entry_is_refused_saying_where(data, message):
    with pytest.raises(RecordError, match=message):
        decode(data)


def test_only_registered_types_are_written():
    with pytest.raises(RecordError, match="cannot hold a set"):
        encode({1, 2})
