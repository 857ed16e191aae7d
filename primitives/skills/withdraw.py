"""withdraw: back the socket off a head whose target is no longer known clear, to look again.

The socket's guarded descent stopped on something over the head that the camera had not
seen (or the image and the touch disagree, docs/cross-validation.md). The tool backs off as
retract does, but the fastener does not need a person: what the touch felt stays in its
reading, so that locate's next look, or a push, is grounded with it.
"""

from __future__ import annotations

from primitives.skills.retract import Retract


class Withdraw(Retract):
    """Stop the spindle and back off along the tool axis, keeping the touch's evidence."""

    name = "withdraw"
