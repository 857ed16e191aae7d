"""release: open the fingers and back off a nut they slipped round, so that a socket can turn it.

The fingers turn a nut by friction on two flats, with a grip sized for the pads' rated friction
(domain/tool_rack.py, FingerGrip). When they slip round the nut both ways the nut is not called
seized (nut_turning: a slippery nut and a seized one slip alike); the reading says the fingers
slipped, ``turns`` then leaves the nut to the rack's sockets, and the gripper lets go as retract
does, without handing the nut over.
"""

from __future__ import annotations

from primitives.skills.retract import Retract


class Release(Retract):
    """Open the fingers and back off along the tool axis, keeping the reading's slip."""

    name = "release"
