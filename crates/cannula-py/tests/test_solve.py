"""Solves from Python against independent references: the closed form against the numerical
solver, the CLI's own report, central differences of the loaded model, the batch against single
solves."""
import json
import subprocess

import numpy as np
import pytest

import cannula


def selected(eqs):
    return next(e for e in eqs if e.selected)


def test_report_is_the_cli_json(cli):
    # The same text as `cannula solve SCENE --format json --shape`, for scenes with sweeps,
    # lists, loads and three tubes.
    for name in ["full-overlap", "snap-sweep", "tip-load", "three-tube"]:
        scene = cannula.Scene.load(name)
        got = scene.report_json(shape=True)
        want = subprocess.run([cli, "solve", name, "--format", "json", "--shape"], capture_output=True, text=True, check=True).stdout
        assert got == want, name
        assert scene.report(shape=True) == json.loads(want)


def test_solve_equals_the_report_and_the_closed_form_equals_shooting():
    scene = cannula.Scene.load("full-overlap")
    a, b = scene.configurations()
    rep = scene.report()
    for k in [0, 7, 14]:
        eqs = scene.robot.solve(a[k], b[k])
        e = selected(eqs)
        step = rep["steps"][k]["models"]
        bt = next(m for m in step if m["model"] == "bending_torsion")
        tip = np.array(bt["equilibria"][bt["selected"]]["tip_m"])
        assert np.max(np.abs(e.tip_position - tip)) < 1e-12
        assert e.method == "closed_form"
        # A second method: the numerical boundary-value solver finds the same equilibria.
        numeric = cannula.Robot(scene.robot.tubes, max_step=2.5e-4, closed_form=False).solve(a[k], b[k])
        assert len(numeric) == len(eqs)
        for x, y in zip(sorted(eqs, key=lambda e: e.energy), sorted(numeric, key=lambda e: e.energy)):
            assert x.stable == y.stable
            assert np.max(np.abs(x.tip_position - y.tip_position)) < 1e-9
            assert abs(x.energy - y.energy) < 1e-9 * abs(x.energy)


def test_shape_arrays_are_consistent():
    scene = cannula.Scene.load("three-tube")
    a, b = scene.configurations()
    e = selected(scene.robot.solve(a[0], b[0]))
    sh = e.shape
    k = len(sh["s"])
    assert sh["position"].shape == (k, 3) and sh["frame"].shape == (k, 3, 3)
    assert sh["psi"].shape == (3, k) and sh["phi"].shape == (k,)
    assert np.allclose(sh["position"][-1], e.tip_position, atol=0)
    # The frames are rotations; the tangent integrates to the positions (trapezoid, 0.25 mm).
    f = sh["frame"]
    assert np.max(np.abs(np.einsum("kji,kjl->kil", f, f) - np.eye(3))) < 1e-12
    ds = np.diff(sh["s"])
    chord = np.diff(sh["position"], axis=0)
    trapezoid = 0.5 * (f[1:, :, 2] + f[:-1, :, 2]) * ds[:, None]
    assert np.max(np.abs(chord - trapezoid)) < 1e-7
    # ψ_i at each tube's tip is the reported tip angle.
    for i in range(3):
        j = np.searchsorted(sh["s"], sh["tube_tips"][i])
        assert abs(sh["psi"][i, j] - e.tip_angles[i]) < 1e-12


def test_loaded_compliance_is_the_central_difference():
    scene = cannula.Scene.load("three-tube")
    a, b = scene.configurations()
    robot = scene.robot
    f0 = np.array([0.05, -0.02, 0.01])
    e = selected(robot.solve(a[0], b[0], force=f0))
    assert e.compliance.shape == (6, 6) and e.jacobian_alpha.shape == (6, 3)
    assert np.allclose(e.base_force, -f0, atol=1e-12)
    h = 1e-4  # [N]
    for j in range(3):
        d = np.zeros(3)
        d[j] = h
        up = selected(robot.solve(a[0], b[0], force=f0 + d, shape=False)).tip_position
        dn = selected(robot.solve(a[0], b[0], force=f0 - d, shape=False)).tip_position
        fd = (up - dn) / (2 * h)
        assert np.max(np.abs(fd - e.compliance[:3, j])) < 1e-6 * np.max(np.abs(e.compliance[:3, :3]))
    # ∂tip/∂α against central differences.
    h = 1e-6
    for j in range(3):
        d = np.zeros(3)
        d[j] = h
        up = selected(robot.solve(a[0] + d, b[0], force=f0, shape=False)).tip_position
        dn = selected(robot.solve(a[0] - d, b[0], force=f0, shape=False)).tip_position
        assert np.max(np.abs((up - dn) / (2 * h) - e.jacobian_alpha[:3, j])) < 1e-6


def walk(n_rows, seed=1):
    """A random walk of the three-tube scene's configurations (every α and β moves)."""
    scene = cannula.Scene.load("three-tube")
    a, b = scene.configurations()
    rng = np.random.default_rng(seed)
    alpha = a[0] + np.cumsum(rng.uniform(-1, 1, (n_rows, 3)) * np.radians(3), axis=0)
    beta = np.clip(b[0] + np.cumsum(rng.uniform(-1, 1, (n_rows, 3)) * 1e-4, axis=0), b[0] - 0.005, b[0] + 0.005)
    beta = np.minimum(beta, 0.0)
    beta[:, 1] = np.minimum(beta[:, 1], beta[:, 0])
    beta[:, 2] = np.minimum(beta[:, 2], beta[:, 1])
    return scene.robot, alpha, beta


def test_batch_rows_equal_single_solves_and_do_not_depend_on_threads():
    robot, alpha, beta = walk(300)
    par = robot.batch(alpha, beta, accuracy=1e-9)
    ser = robot.batch(alpha, beta, accuracy=1e-9, parallel=False)
    for k in par:
        assert np.array_equal(par[k], ser[k]), k
    assert par["tip_position"].shape == (300, 3) and par["tip_frame"].shape == (300, 3, 3)
    assert par["stable"].all() and par["converged"].all()
    names = cannula.follow_names(par["follow"])
    assert (names[::64] == "started").all() and (names == "continued").sum() == 300 - 5
    # Each row is the stable equilibrium a full solve selects (tip within the accuracy asked for).
    for k in [0, 63, 64, 150, 299]:
        e = selected(robot.solve(alpha[k], beta[k], shape=False))
        assert np.max(np.abs(par["tip_position"][k] - e.tip_position)) < 2e-9
    # A (n,) β is used for every row.
    one = robot.batch(alpha[:10], beta[0])
    assert one["tip_position"].shape == (10, 3)
    # The follower's warm solves continue the branch like the batch's rows.
    f = robot.follower(alpha[0], beta[0])
    tips = np.array([f.solve(alpha[k], beta[k]).tip_position for k in range(64)])
    assert np.max(np.abs(tips - par["tip_position"][:64])) < 1e-12


def test_a_loaded_batch_equals_loaded_single_solves_and_balances_the_force():
    robot, alpha, beta = walk(150, seed=3)
    force = np.array([0.1, -0.05, 0.02])  # [N] at the tip
    par = robot.batch(alpha, beta, accuracy=1e-9, force=force)
    ser = robot.batch(alpha, beta, accuracy=1e-9, force=force, parallel=False)
    for k in par:
        assert np.array_equal(par[k], ser[k]), k
    assert par["stable"].all() and par["converged"].all()
    assert (cannula.follow_names(par["follow"])[::64] == "started").all()
    # No distributed load: the plate takes the tip force back, -F on every row (carried along
    # the integrated frames: within their rotation error, about the accuracy / length, 1e-8).
    assert np.max(np.abs(par["base_force"] + force)) < 1e-8 * np.linalg.norm(force)
    # Each row is the loaded equilibrium a full loaded solve selects, within the accuracy.
    for k in [0, 40, 63, 64, 149]:
        e = selected(robot.solve(alpha[k], beta[k], force=force, shape=False))
        assert np.max(np.abs(par["tip_position"][k] - e.tip_position)) < 2e-9, k
        assert np.max(np.abs(par["base_moment"][k] - e.base_moment)) < 1e-9, k
    # The load moves the tip: not the unloaded rows.
    free = robot.batch(alpha, beta, accuracy=1e-9)
    assert np.min(np.linalg.norm(par["tip_position"] - free["tip_position"], axis=1)) > 1e-4
    assert "base_force" not in free
    with pytest.raises(TypeError, match=r"force: expected 3 values \[N\]"):
        robot.batch(alpha, beta, force=[0.1, 0.0])


def test_sweep_snaps_where_the_cli_does():
    scene = cannula.Scene.load("snap-sweep")
    rep = scene.report()
    a, b = scene.configurations()
    sw = scene.robot.sweep(a[0], b[0], input="alpha", tube=1, values=a[:, 1])
    assert len(sw["snaps"]) == len(rep["snaps"]) >= 1
    for got, want in zip(sw["snaps"], rep["snaps"]):
        assert abs(got["at"] - want["at"]) < 1e-6  # [rad]
        assert abs(got["energy_released"] - want["energy_released_j"]) < 1e-9
        assert got["before"].stable and got["after"].stable
        assert got["energy_released"] > 0
    assert sw["stable"].all()


def test_follow_through_a_fold_stops_and_locates_it():
    # snap-sweep turns the inner tube in 2° steps and snaps where the sweep finds its fold.
    scene = cannula.Scene.load("snap-sweep")
    a, b = scene.configurations()
    sw = scene.robot.sweep(a[0], b[0], input="alpha", tube=1, values=a[:, 1])
    fold = sw["snaps"][0]["at"]
    # The scene's own tips along its sweep (the branch it follows, snapping at the fold).
    steps = scene.report()["steps"][:151]
    bt = [next(m for m in st["models"] if m["model"] == "bending_torsion") for st in steps]
    tips = np.array([m["equilibria"][m["selected"]]["tip_m"] for m in bt])
    strokes = [(x, x) for x in b[0]]
    p = scene.robot.follow(tips, a[0], b[0], strokes=strokes, margin=0.05)
    s = p["stopped"]
    assert s is not None and s["reason"] == "margin", s
    assert np.all(np.degrees(a[: len(p["alpha"]), 1]) < np.degrees(fold))
    f = s["fold"]
    assert f is not None and 0.0 <= f["margin"] < 0.02, f
    assert abs((f["alpha"][1] - f["alpha"][0]) - fold) < np.radians(0.02), (np.degrees(f["alpha"]), np.degrees(fold))
    assert np.allclose(f["beta"], b[0], atol=1e-12)


def test_arrays_are_rust_buffers_not_copies():
    """Arrays come back in the Vec Rust filled (numpy's view of a PySliceContainer), not copied."""
    scene = cannula.Scene.load("three-tube")
    a, b = scene.configurations()

    def owner(x):
        while isinstance(x, np.ndarray):
            assert not x.flags.owndata
            x = x.base
        return type(x).__name__

    eq = scene.robot.solve(a[0], b[0])[0]
    rows = scene.robot.batch(a, b)
    for arr in [eq.tip_position, eq.shape["position"], eq.shape["psi"], rows["tip_position"], rows["tip_frame"], rows["stable"]]:
        assert owner(arr) == "PySliceContainer"
        assert arr.flags.c_contiguous


def test_reach_finds_a_forward_tip_and_refuses_bad_input():
    scene = cannula.Scene.load("three-tube")
    robot = scene.robot
    a, b = scene.configurations()
    eq = next(e for e in robot.solve(a[1], b[1], shape=False) if e.selected)
    strokes = [(x - 0.01, min(x + 0.01, 0.0)) for x in b[1]]
    r = robot.reach(eq.tip_position, strokes=strokes, margin=0.05)
    assert r["status"] == "reached" and r["error"] < 1e-9 and r["margin"] >= 0.05
    assert all(lo - 1e-12 <= x <= hi + 1e-12 for x, (lo, hi) in zip(r["beta"], strokes))
    again = next(e for e in robot.solve(r["alpha"], r["beta"], shape=False) if e.stable and np.linalg.norm(e.tip_position - eq.tip_position) < 1e-6)
    assert np.linalg.norm(again.tip_position - eq.tip_position) < 1e-9
    assert r["equilibrium"].jacobian_alpha.shape == (6, 3)
    with pytest.raises(ValueError, match=r"target\[1\] = NaN"):
        robot.reach([0.0, float("nan"), 0.1])
    with pytest.raises(ValueError, match="margin = -0.1"):
        robot.reach([0.0, 0.0, 0.1], margin=-0.1)


def test_follow_tracks_a_line_from_where_the_robot_is():
    scene = cannula.Scene.load("three-tube")
    robot = scene.robot
    a, b = scene.configurations()
    eq = next(e for e in robot.solve(a[1], b[1], shape=False) if e.selected)
    # A line between two reachable tips: here and with the inner tube turned by 5° more.
    turned = a[1] + np.radians([0.0, 0.0, 5.0])
    end = next(e for e in robot.solve(turned, b[1], shape=False) if e.selected)
    line = eq.tip_position + np.outer(np.linspace(0.0, 1.0, 11), end.tip_position - eq.tip_position)
    strokes = [(x - 0.01, min(x + 0.01, 0.0)) for x in b[1]]
    p = robot.follow(line, a[1], b[1], strokes=strokes, margin=0.05)
    assert p["stopped"] is None, p["stopped"]
    assert p["tip"].shape == (11, 3) and p["alpha"].shape == (11, 3)
    assert np.all(p["error"] <= 1e-9) and np.all(p["margin"] >= 0.05)
    # The first answer is where the robot is; every answer solved forward again lands on its target.
    assert np.allclose(p["alpha"][0], a[1], atol=1e-9) and np.allclose(p["beta"][0], b[1], atol=1e-12)
    for k in [3, 10]:
        again = [e for e in robot.solve(p["alpha"][k], p["beta"][k], shape=False) if e.stable]
        assert min(np.linalg.norm(e.tip_position - line[k]) for e in again) < 1e-9
    # One resolved-rate step per target: a tracking error, each answer still on the branch.
    q = robot.follow(line, a[1], b[1], strokes=strokes, margin=0.05, steps_per_target=1)
    assert q["stopped"] is None and q["error"].max() > p["error"].max() and np.all(q["margin"] >= 0.05)
    with pytest.raises(ValueError, match="targets.shape"):
        robot.follow(line[:, :2], a[1], b[1])
    with pytest.raises(ValueError, match="steps_per_target = 0"):
        robot.follow(line, a[1], b[1], steps_per_target=0)
