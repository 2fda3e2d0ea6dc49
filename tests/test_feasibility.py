"""Provable infeasibility before optimising (issue #21): exit 2 naming the point, the same words
from every source of the limits, and no optimiser evaluation."""

from __future__ import annotations

import math
import numpy as np
import pytest

import robopath as rp
from conftest import CONFIGS
from robopath import planner
from robopath.cli import main
from robopath.config import load_config
from robopath.constraints import families, family

EXAMPLE1 = CONFIGS / "example1_bezier.toml"
SCARA_DAT = CONFIGS.parent.parent.parent / "configs" / "SCARA.DAT"
URDF = CONFIGS.parent / "urdf" / "scara.urdf"
LIMIT_LINES = {"position": 4, "velocity": 5, "acceleration": 6, "jerk": 7, "torque": 8,
               "tip_acceleration": 9}


@pytest.fixture
def no_optimiser(monkeypatch):
    """Fail the test if any optimiser is called (the refusal comes before any evaluation)."""
    def refuse(name):
        raise AssertionError(f"optimiser {name} was called")
    monkeypatch.setattr(planner, "get_method", refuse)


def config_text(limits: dict[str, str], extra: str = "") -> str:
    """Example 1 with some [limits] lines replaced."""
    lines = []
    for line in EXAMPLE1.read_text().splitlines():
        key = line.split("=")[0].strip()
        if key in limits:
            line = f"{key} = {limits.pop(key)}"
        lines.append(line.replace('"../urdf/scara.urdf"', f'"{URDF}"'))
    return "\n".join(lines) + "\n" + extra


def error_of(argv, capsys) -> tuple[int, str]:
    code = main(argv)
    return code, capsys.readouterr().err.strip()


# (family, SCARA.DAT line values, the config's entry, the words after the location)
CASES = [
    ("velocity", "10, 200, -150, 150", "[[10, 200], [-150, 150]]",
     "a velocity limit must allow zero (lower < 0 < upper): got [10, 200]; the arm is at rest "
     "where the path starts and ends, so no timing meets it"),
    ("jerk", "-60, 60, -60, -5", "[[-60, 60], [-60, -5]]",
     "a jerk limit must allow zero (lower < 0 < upper): got [-60, -5]; the arm is at rest "
     "where the path starts and ends, so no timing meets it"),
    ("acceleration", "90, -90, -70, 70", "[[90, -90], [-70, 70]]",
     "lower 90 must be below upper -90"),
    ("velocity", "-1e-12, 1e-12, -150, 150", "[[-1e-12, 1e-12], [-150, 150]]",
     "a velocity limit of -1e-12 deg/s is below the floor of physical values (robopath takes "
     "magnitudes from 0.001 to 1e+06 deg/s)"),
    ("acceleration", "-1e308, 1e308, -70, 70", "[[-1e308, 1e308], [-70, 70]]",
     "an acceleration limit of -1e+308 deg/s^2 is above the ceiling of physical values "
     "(robopath takes magnitudes from 0.001 to 1e+08 deg/s^2)"),
    ("tip_acceleration", "0", "0",
     "a tip acceleration limit must be > 0: got 0; no motion meets it"),
]


@pytest.mark.parametrize("name, dat_line, entry, words", CASES)
def test_the_config_and_scara_dat_give_the_same_exit_and_words(name, dat_line, entry, words,
                                                               tmp_path, capsys,
                                                               no_optimiser):
    lines = SCARA_DAT.read_text().splitlines()
    lineno = LIMIT_LINES[name]
    lines[lineno - 1] = dat_line
    dat = tmp_path / "BAD.DAT"
    dat.write_text("\n".join(lines) + "\n")
    code, err = error_of(["plan", str(EXAMPLE1), "--scara-dat", str(dat), "--quiet"], capsys)
    joint = "" if name == "tip_acceleration" else \
        f", joint {2 if name == 'jerk' else 1}"
    assert code == 2
    assert err == f"robopath: error: {dat}: line {lineno}{joint}: {words}"

    cfg = tmp_path / "bad.toml"
    cfg.write_text(config_text({name: entry}))
    code, err2 = error_of(["plan", str(cfg), "--quiet"], capsys)
    index = "" if name == "tip_acceleration" else f"[{1 if name == 'jerk' else 0}]"
    assert code == 2
    assert err2 == f"robopath: error: {cfg}: limits.{name}{index}: {words}"
    # The API: the same words, one RobopathError.
    with pytest.raises(rp.RobopathError) as info:
        rp.plan(str(EXAMPLE1), limits={name: __import__("tomllib").loads(f"x = {entry}")["x"]})
    assert str(info.value).endswith(f"limits.{name}{index}: {words}")


def test_every_family_declares_a_physical_range_that_the_words_quote():
    for fam in families():
        assert fam.magnitudes, fam.name
        for unit, (floor, ceiling) in fam.magnitudes.items():
            assert 0 <= floor < 1e-2 and ceiling >= 1e3, (fam.name, unit)
            joint_unit = None if unit == "*" else unit
            if floor > 0:
                below = fam.limit_problem(-floor / 2 if fam.two_sided else None, floor / 2,
                                          joint_unit)
                assert below and "below the floor" in below and f"{floor:g}" in below
            above = fam.limit_problem(None if fam.limit_kind == "lower" else -2 * ceiling
                                      if fam.limit_kind == "pairs" else None,
                                      2 * ceiling if fam.limit_kind != "lower" else None,
                                      joint_unit) if fam.limit_kind != "lower" else \
                fam.limit_problem(2 * ceiling, None, joint_unit)
            assert above and "above the ceiling" in above and f"{ceiling:g}" in above
            inside = math.sqrt(max(floor, 1e-9) * ceiling)
            assert fam.limit_problem(-inside if fam.limit_kind == "pairs" else None
                                     if fam.limit_kind == "upper" else inside,
                                     inside if fam.limit_kind != "lower" else None,
                                     joint_unit) is None, fam.name
    # A one-sided torque limit keeps its zero bound (not a magnitude).
    assert family("torque").limit_problem(-10.0, 0.0, "deg") is None


def test_a_joint_waypoint_outside_the_urdf_position_limit_is_refused_at_once(tmp_path, capsys,
                                                                             no_optimiser):
    cfg = tmp_path / "ur5.toml"
    cfg.write_text('title = "ur5"\n[robot]\nurdf = "erd:ur5"\n[limits]\nfrom_urdf = true\n'
                   "acceleration = [[-90, 90]]\n"
                   '[path]\ncurve = "joints"\npoints = [[0, -90, 90, -90, -90, 0], '
                   "[30, -60, 60, -90, -90, 400], [60, -45, 30, -90, -90, 0]]\n")
    text = cfg.read_text().replace("acceleration = [[-90, 90]]",
                                   "acceleration = [" + ", ".join(["[-90, 90]"] * 6) + "]")
    cfg.write_text(text)
    code, err = error_of(["plan", str(cfg), "--quiet"], capsys)
    assert code == 2
    assert err == (f"robopath: error: {cfg}: knot 2: joint wrist_3_joint at 400 deg is outside "
                   "its position limit [-360, 360] deg (limits.position or the URDF's); the "
                   "spline passes through every knot, so no timing meets it: move "
                   "path.points[1]")


def test_rest_ends_whose_holding_torque_exceeds_the_limit_are_refused(tmp_path, capsys,
                                                                      no_optimiser):
    """The SCARA in a vertical plane (gravity along -y) with rest ends: holding it still at
    knot 1 takes 23.6 N m at joint 1, beyond 20 N m. The number is the re-check's torque at
    t = 0 of a slow rest-to-rest timing (zero velocity and acceleration there)."""
    cfg = tmp_path / "vertical.toml"
    cfg.write_text(config_text({}, "").replace("[robot]", "[robot]\ngravity = [0, -9.81, 0]")
                   .replace("[path]", '[path]\nboundary = "rest"'))
    code, err = error_of(["plan", str(cfg), "--quiet", "--optimizer", "slsqp"], capsys)
    assert code == 2
    prefix = (f"robopath: error: {cfg}: knot 1: holding the arm still there (path.boundary = "
              "\"rest\": zero velocity and acceleration) takes ")
    assert err.startswith(prefix) and err.endswith(
        " N m at joint joint1, beyond its torque limit [-20, 20] N m: no timing meets it")
    needed = float(err[len(prefix):].split()[0])
    # Pinocchio's RNEA at rest, by hand: the URDF with joints 3 and 4 at 0, knot 1's angles.
    import pinocchio as pin

    model = pin.buildModelFromUrdf(str(URDF))
    model.gravity.linear = np.array([0.0, -9.81, 0.0])
    q = np.zeros(model.nq)
    q[:2] = planner.build_problem(load_config(cfg)).joint_knots[0]
    tau = pin.rnea(model, model.createData(), q, np.zeros(model.nv), np.zeros(model.nv))
    assert needed == pytest.approx(float(tau[0]), abs=1e-3)    # printed to 6 digits
    assert needed < -20.0


def test_intervals_longer_than_robopath_plans_are_refused(tmp_path, capsys, no_optimiser):
    """0.001 deg/s (the floor) over a 1500 deg joint move: eq. 4.17 asks 1.5e6 s of one
    interval, beyond the 1e6 s robopath plans and reads back."""
    cfg = tmp_path / "slow.toml"
    cfg.write_text(f'title = "slow"\n[robot]\nurdf = "{URDF}"\njoints = ["joint1", "joint2"]\n'
                   "[limits]\n"
                   "velocity = [[-0.001, 0.001], [-0.001, 0.001]]\n"
                   '[path]\ncurve = "joints"\npoints = [[0, 0], [1500, 10]]\n')
    code, err = error_of(["plan", str(cfg), "--quiet"], capsys)
    assert code == 2
    assert err == (f"robopath: error: {cfg}: limits.velocity: interval 1 needs at least "
                   "1.5e+06 s at these velocity limits (eq. 4.17), beyond the 1e+06 s robopath "
                   "plans: raise the velocity limits or shorten the path")


def test_the_slowest_and_fastest_physical_limits_plan_and_load_back(tmp_path):
    """At the floor and the ceiling of the velocity range the plan's result is one that plot
    and check accept (intervals from 1e-6 s to 1e6 s, loaded back)."""
    from robopath.output.rebuild import load_result

    for scale in (1e-3, 1e6):
        cfg = tmp_path / f"v{scale:g}.toml"
        cfg.write_text(f'title = "v"\n[robot]\nurdf = "{URDF}"\njoints = ["joint1", "joint2"]\n'
                       "[limits]\n"
                       f"velocity = [[-{scale}, {scale}], [-{scale}, {scale}]]\n"
                       '[path]\ncurve = "joints"\npoints = [[0, 0], [20, 10], [40, 0]]\n'
                       '[optimizer]\nmethod = "slsqp"\n')
        r = rp.plan(str(cfg))
        assert r.feasible
        out = tmp_path / f"r{scale:g}.json"
        out.write_text(r.to_json())
        data = load_result(out)
        assert 1e-6 <= min(data["intervals"]) and max(data["intervals"]) <= 1e6
        assert main(["check", str(cfg), "--intervals-from", str(out), "--quiet"]) == 0
        if scale == 1e-3:      # 20 deg at 0.001 deg/s: at least 2e4 s per span (eq. 4.17)
            assert 4e4 <= r.total_time <= 2 * 1e6
            assert not [n for n in r.notes if "1 ms floor" in n]
        else:                  # 20 deg at 1e6 deg/s would take 2e-5 s: the floor, said
            np.testing.assert_allclose(r.intervals, [1e-3, 1e-3], rtol=1e-9)
            assert "2 of 2 knot intervals are at robopath's 1 ms floor on an interval" in \
                " ".join(r.notes)


# ------------------------------------------------------------------------------ inertias
def scara_urdf(tmp_path, edit) -> Path:
    text = edit(URDF.read_text())
    path = tmp_path / "arm.urdf"
    path.write_text(text)
    return path


def plan_urdf(tmp_path, urdf, capsys, torque: bool = True) -> tuple[int, str]:
    limits = {} if torque else {"torque": "[[], []]"}
    cfg = tmp_path / "c.toml"
    cfg.write_text(config_text(limits).replace(f'"{URDF}"', f'"{urdf}"'))
    return error_of(["plan", str(cfg), "--optimizer", "slsqp", "--quiet"], capsys)


def second(text: str, old: str, new: str) -> str:
    """``text`` with the second occurrence of ``old`` replaced (link2's inertial)."""
    i = text.index(old, text.index(old) + 1)
    return text[:i] + new + text[i + len(old):]


def test_a_negative_izz_is_refused_naming_the_link(tmp_path, capsys, no_optimiser):
    urdf = scara_urdf(tmp_path, lambda t: second(t, 'izz="0.0039"', 'izz="-0.0039"'))
    code, err = plan_urdf(tmp_path, urdf, capsys)
    assert code == 2
    assert err == (f"robopath: error: {urdf}: link 'link2' (the body of joint 'joint2'): its "
                   "inertia is not positive semi-definite (principal moments -0.0039, 0.0011, "
                   "0.0039 kg m^2; a negative ixx, iyy or izz?)")


def test_moments_breaking_the_triangle_inequality_are_refused(tmp_path, capsys, no_optimiser):
    urdf = scara_urdf(tmp_path, lambda t: second(
        t, 'ixx="0.0039" iyy="0.0011" izz="0.0039"', 'ixx="0.001" iyy="0.001" izz="0.01"'))
    code, err = plan_urdf(tmp_path, urdf, capsys)
    assert code == 2
    assert err.endswith("link 'link2' (the body of joint 'joint2'): its principal moments "
                        "0.001, 0.001, 0.01 kg m^2 break the triangle inequality (each at most "
                        "the sum of the other two): no body has them")


def strip_inertials(text: str, which: int | None = None) -> str:
    """The URDF without its <inertial> elements (``which``: only that one, 0-based)."""
    import re

    blocks = list(re.finditer(r"<inertial>.*?</inertial>", text, flags=re.S))
    for k, m in reversed(list(enumerate(blocks))):
        if which is None or k == which:
            text = text[:m.start()] + text[m.end():]
    return text


def test_a_torque_limit_on_a_joint_that_moves_no_mass_is_refused(tmp_path, capsys,
                                                                 no_optimiser):
    urdf = scara_urdf(tmp_path, strip_inertials)
    code, err = plan_urdf(tmp_path, urdf, capsys)
    assert code == 2
    assert err.endswith(": limits.torque[0]: joint joint1 moves no mass (no link from it "
                        f"outwards has an <inertial> with mass in {urdf}): its torque is 0 "
                        "whatever the timing; give the links their inertials, or leave joint "
                        "joint1 unlimited ([])")


def test_massless_joints_without_torque_limits_plan_and_say_so(tmp_path):
    urdf = scara_urdf(tmp_path, strip_inertials)
    cfg = tmp_path / "c.toml"
    cfg.write_text(config_text({"torque": "[[], []]"}).replace(f'"{URDF}"', f'"{urdf}"')
                   .replace('method = "hooke-jeeves"', 'method = "slsqp"'))
    r = rp.plan(str(cfg))
    assert r.feasible
    assert any("joint joint1 moves no mass" in n and "reported as 0" in n for n in r.notes)
    torque = r.to_dict()["constraints"]["torque"]
    assert max(map(abs, torque["min"] + torque["max"])) == 0.0


def test_a_joint_whose_own_link_is_massless_gets_a_note(tmp_path):
    """link1 without <inertial>, link2 with: joint 1 still carries link 2 (torque-limited and
    planned), said in a note."""
    urdf = scara_urdf(tmp_path, lambda t: strip_inertials(t, 0))
    cfg = tmp_path / "c.toml"
    cfg.write_text(config_text({}).replace(f'"{URDF}"', f'"{urdf}"')
                   .replace('method = "hooke-jeeves"', 'method = "slsqp"'))
    r = rp.plan(str(cfg))
    assert r.feasible
    assert any("joint joint1's own link has no mass" in n for n in r.notes), r.notes

