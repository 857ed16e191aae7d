"""Evidence: the raw sensor measurements a skill made, which ``predicates/`` turns into beliefs.

A skill never decides a predicate. It returns what it measured (forces, angles, crops), and a
grounding in ``predicates/`` (a torch model, or the geometric rule it replaces) turns that into
probabilities. Evidence is frozen and hashable, so a grounding may cache its answer per item.
"""

from __future__ import annotations

from dataclasses import dataclass

#: Order of the four lateral probe moves in the tool frame (neurosymbolic paper §III.C).
PROBE_MOVES = ("+x", "-x", "+y", "-y")


@dataclass(frozen=True)
class ContactEvidence:
    """What the nut-runner's sleeve measured when the contact state was to be decided.

    The force window F(n) of eq. 6 (neurosymbolic paper) held still at contact: sleeve force
    ``window_fz`` and lateral wrist forces ``window_fx``/``window_fy`` (N; empty when the skill
    held no window). The active probe: ``rim_offset`` is the sleeve rim's height at contact
    minus the located head top (m, along the head normal); per move of :data:`PROBE_MOVES`,
    ``lateral_rise`` is the lateral force after the move minus before it (N), ``stopped``
    whether the force guard stopped the move, and ``sleeve_change`` the sleeve force after the
    move minus before the probe (N); ``turn_angles`` is how far a slow low-torque turn of the
    socket went each way (rad; a socket over the flats does not turn). ``socket_depth`` and
    ``protrusion`` (m) are the geometry the expected rim offsets come from.
    """

    rim_offset: float
    lateral_rise: tuple[float, float, float, float]
    stopped: tuple[bool, bool, bool, bool]
    sleeve_change: tuple[float, float, float, float]
    turn_angles: tuple[float, float]
    socket_depth: float
    protrusion: float
    window_fz: tuple[float, ...] = ()
    window_fx: tuple[float, ...] = ()
    window_fy: tuple[float, ...] = ()
