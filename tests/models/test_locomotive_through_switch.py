"""models/locomotive_through_switch.py: the locomotive's switch track side (sections and check
rails at each wheelset, each wheelset on its own track frame at its track coordinate) and the
disk cache of the section tables. No run here (validation/locomotive_switch.py)."""

import numpy as np
import pytest

from models import bogie_frame
from models import freight_locomotive as loco
from models import locomotive_through_switch as lts
from wheelrail import check_rail, switch

R0 = loco.PARAMETERS["wheel_radius"]


@pytest.fixture(scope="module")
def tables():
    """The plain section before the toe and the blade at the toe, for the locomotive's r0."""
    return switch.section_tables(**lts.TABLE_GRID, which=[0, 1], nominal_radius=R0)


@pytest.fixture(scope="module")
def model(tables):
    data = loco.frame_data(mesh_size=bogie_frame.COARSE_MESH_SIZE, n_modes=4, stresses=False)
    return lts.build_model(1.0, data=data, tables=tables)


def test_track_side(model, tables):
    """Each wheelset k sits on its track frame at s = S_CENTRE + x_k (the route's start is
    straight along x: world x = s, exactly), with the switch's two sections in its contact
    (``pack_sections`` header: the section count) and a right-wheel check rail at the
    layout's extent, its face at gauge/2 − 41 mm = 676.5 mm and the contact 14 mm below the
    locomotive's r0 (exact: the packed inputs)."""
    lay = switch.layout()
    s0, _ = lts.start_coordinates(0.0)
    for k in range(1, 5):
        x = [model.bodies[f"{b}_{k}"].position[0] for b in ("wheelset", "sleeper")]
        x.append(model.frames[f"track_frame_{k}"].functions["x"](0.0)[0])
        np.testing.assert_allclose(x, s0[k - 1], rtol=0, atol=1e-12)
        p = np.asarray(model.forces[f"contact_{k}"].params["params"])
        assert int(p[18]) == len(tables)
        c = np.asarray(model.forces[f"check_rail_{k}"].params["params"])
        assert c[0] == check_rail.SIDES["right"]
        np.testing.assert_allclose(c[[2, 3, 4, 7]], [0.6765, lay.check_start, lay.check_end,
                                                     R0 + 0.014], rtol=0, atol=1e-12)
    assert s0[0] < lay.toe and s0[-1] > 0.0


def test_tables_for_r0(tables):
    """The tables are of the locomotive's wheels: the rolling radius at y = 0 is r0 within
    the S1002 / UIC60 1:40 radius difference of a centred wheelset (< 0.1 mm), against
    0.46 m of the default."""
    for _, t in tables:
        r = float(np.interp(0.0, t.y, t.r_left))
        assert abs(r - R0) < 1e-4


def test_cache_round_trip(tables, tmp_path, monkeypatch):
    """Saved and loaded tables are equal field by field (bitwise: npz), under a key that
    changes with r0; the file is named by the key."""
    monkeypatch.setenv("FMBS_CACHE", str(tmp_path))
    path = lts.cache_dir() / "t.npz"
    lts._save(path, tables)
    back = lts._load(path)
    assert [s for s, _ in back] == [s for s, _ in tables]
    for (_, a), (_, b) in zip(tables, back):
        for name in a.columns() + ("y",):
            np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert lts.table_key(R0) != lts.table_key(0.46)
    assert lts.cache_dir() == tmp_path


def test_bad_input(tables):
    with pytest.raises(ValueError, match="t_end"):
        lts.build_model(0.0, tables=tables)
    with pytest.raises(ValueError, match="switch_tables"):
        loco.build_model(switch_tables=tables)
