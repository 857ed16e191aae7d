"""Which bumps search takes for the head: near the belief in the cover's plane, at any height."""

import numpy as np

from domain.iso_hex import hex_size
from primitives.contact.contact_model import reposition
from primitives.contact.sleeve_contact import Geometry
from primitives.skills.search import PLAUSIBLE, plausible


def m12_geometry(belief: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> Geometry:
    dims = hex_size("M12")
    return Geometry(
        head_top=np.asarray(belief),
        normal=np.array([0.0, 0.0, 1.0]),
        yaw=0.0,
        dims=dims,
        protrusion=dims.k,
        socket_depth=dims.k,
        socket_radius=0.0105,
        head_radius=0.5 * (dims.s / 2 + dims.corner_radius),
    )


def test_a_flank_met_from_the_cover_below_a_tall_head_is_the_head() -> None:
    # a fumble slid the socket off an M12's top onto the cover, 23 mm off and 14 mm below the top;
    # (bench skills insert, seed 0, trial 127; the true head at the origin, believed 4.9 mm off);
    # the flank pushes back against the slide back towards it
    geo = m12_geometry(belief=(-0.0049, -0.0010, 0.0))
    sleeve = np.array([-0.0213, 0.0018, -0.0144])
    estimate = reposition(sleeve, np.array([-30.0, 7.0, 0.8]), geo.socket_radius, geo.head_radius)
    assert float(np.linalg.norm(estimate - geo.head_top)) > PLAUSIBLE  # as far in space ...
    assert plausible(geo, estimate)  # ... but near in the plane the sleeve slides in


def test_a_bump_that_puts_the_head_far_off_in_the_plane_is_something_else() -> None:
    geo = m12_geometry()
    neighbour = np.array([0.0, PLAUSIBLE + 0.002, -0.0144])
    assert not plausible(geo, neighbour)
    assert plausible(geo, neighbour, np.array([0.004, 0.0, -0.0144]))  # the head-on reading is near
