"""Tapered, intrinsically curved rat-like whisker (C2): MuJoCo twin against the general elastica."""

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

import whisker  # noqa: E402
from whisker.compare import compare  # noqa: E402
from whisker.mujoco import default_backend, press  # noqa: E402
from whisker.mujoco.build import compile_xml, design, scene_xml  # noqa: E402
from whisker.mujoco.press import PressTwin  # noqa: E402
from whisker.rat import rat_whisker  # noqa: E402
from whisker.surfaces import Plate  # noqa: E402

pytestmark = pytest.mark.skipif(default_backend() != "flex", reason="needs MuJoCo >= 4 (flex backend)")

W = rat_whisker("C2")
#: the four presses of issue 4 (alpha, delta / L): body contact, from rest
POINTS = [(0.5, 0.1), (0.5, 0.3), (1.0, 0.1), (0.0, 0.2)]
_REFS = {}


def _ref(angle, frac):
    if (angle, frac) not in _REFS:
        _REFS[(angle, frac)] = whisker.press(W, Plate(angle), frac * W.length)
    return _REFS[(angle, frac)]


def _err(angle, frac, n, **kw):
    ref = _ref(angle, frac)
    eq = press(W, Plate(angle), frac * W.length, segments=n, **kw)
    assert ref.success and eq.success, eq.message
    assert eq.contact == ref.contact == "body"
    e = compare(eq, ref)
    return max(e["fx"], e["fy"], e["moment"]), e


@pytest.mark.parametrize("angle, frac", POINTS)
def test_rat_c2_within_1_percent(angle, frac):
    err, e = _err(angle, frac, 40)
    assert err <= 1e-2, e
    # the shape too: the unloaded distal part is the rest shape moved rigidly (no mirrored curvature)
    assert e["shape"] < 2e-3 and e["tip_angle"] < 5e-3, e


def test_rat_c2_error_falls_with_segments():
    worst = [max(_err(a, f, n)[0] for a, f in POINTS) for n in (10, 20, 40)]
    assert worst[0] > worst[1] > worst[2], worst


@pytest.mark.slow
def test_rat_c2_error_at_80_segments():
    worst40 = max(_err(a, f, 40)[0] for a, f in POINTS)
    worst80 = max(_err(a, f, 80)[0] for a, f in POINTS)
    assert worst80 < worst40 and worst80 < 3e-3, (worst40, worst80)


def test_contact_shells_put_the_contact_on_the_rest_arc():
    """With the shells off (flex edges collide) the contact snaps to the polygon: >1 % at this press."""
    with_shells, _ = _err(0.5, 0.1, 40)
    edges, _ = _err(0.5, 0.1, 40, contact_geom="capsule", arc_points=1)
    assert with_shells < 3e-3 and with_shells < 0.3 * edges, (with_shells, edges)


def test_rest_curvature_sign_is_held():
    """A curved flex rod must resist being bent into its mirror image (MuJoCo's dof=2d rod does not)."""
    ds = design(W, 20, natural=True)
    m = compile_xml(scene_xml(ds, None, visual=False), ds)
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    assert np.max(np.abs(d.qfrc_passive)) < 1e-9
    pts = ds.geometry.points / ds.units.length
    for i in range(1, 21):  # mirror the rest polygon about the clamp tangent
        b = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"whisker_{i + 1}")
        j = m.body_jntadr[b] + 1
        assert np.allclose(m.jnt_axis[j], [0, 1, 0])
        d.qpos[m.jnt_qposadr[j]] = -2 * pts[i, 1]
    mujoco.mj_forward(m, d)
    assert np.max(np.abs(d.qfrc_passive)) > 1.0


def test_edges_keep_their_rest_length():
    tw = PressTwin(W, Plate(1.0), 40)
    eq = tw.press(0.1 * W.length)
    assert eq.success, eq.message
    seg = np.hypot(np.diff(eq.x), np.diff(eq.y))
    assert np.max(np.abs(seg / np.diff(eq.s) - 1)) < 1e-6


def test_rat_c2_press_is_fast():
    """Stiffness-following vertex masses: a rat C2 press settles in a few hundred steps (was ~7000)."""
    tw = PressTwin(W, Plate(0.5), 40)
    eq = tw.press(0.3 * W.length)
    assert eq.success, eq.message
    assert tw.nsteps < 1500, tw.nsteps
