"""Bad input from Python: an exception naming the argument or key and the value, in the command
line's wording; a Rust panic is an exception; Ctrl-C stops a long batch."""
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import cannula


@pytest.fixture(scope="module")
def robot():
    return cannula.Scene.load("three-tube").robot


@pytest.fixture(scope="module")
def cfg():
    a, b = cannula.Scene.load("three-tube").configurations()
    return a[0], b[0]


def test_wrong_shapes_and_dtypes(robot, cfg):
    a, b = cfg
    with pytest.raises(ValueError, match=r"alpha\.shape = \[2\]: expected \(3,\) or \(N, 3\)"):
        robot.solve(a[:2], b)
    with pytest.raises(ValueError, match=r"beta\.shape = \[4, 3\]: alpha has 5 rows, beta 4"):
        robot.batch(np.tile(a, (5, 1)), np.tile(b, (4, 1)))
    with pytest.raises(TypeError, match=r"alpha: expected an array of floats \[rad\], got dtype int64"):
        robot.solve(np.zeros(3, dtype=np.int64), b)
    with pytest.raises(TypeError, match=r"beta: expected numbers or an array of floats \[m\]"):
        robot.solve(a, ["x", "y", "z"])
    with pytest.raises(TypeError, match=r"force: expected 3 values \[N\]"):
        robot.solve(a, b, force=[1.0, 2.0])


def test_nan_and_bad_values(robot, cfg):
    a, b = cfg
    bad = a.copy()
    bad[1] = np.nan
    with pytest.raises(ValueError, match=r"alpha\[1\] = NaN: must be finite \[rad\]"):
        robot.solve(bad, b)
    rows = np.tile(b, (3, 1))
    rows[2, 0] = np.inf
    with pytest.raises(ValueError, match=r"beta\[2, 0\] = inf: must be finite \[m\]"):
        robot.batch(np.tile(a, (3, 1)), rows)
    ahead = b.copy()
    ahead[0] = 0.01
    with pytest.raises(ValueError, match=r"beta\[0\] \[m\] = 0.01"):
        robot.solve(a, ahead)
    with pytest.raises(ValueError, match=r"model = \"twisted\": unknown model \(bending_only, transmission_torsion, bending_torsion\)"):
        robot.solve(a, b, model="twisted")
    with pytest.raises(ValueError, match=r"accuracy = -1"):
        robot.batch(a, b, accuracy=-1.0)
    with pytest.raises(ValueError, match=r"loads"):
        robot.solve(a, b, model="bending_only", force=[0.1, 0.0, 0.0])


def test_bad_tubes():
    kw = dict(inner_diameter=0.5e-3, straight_length=0.1, curved_length=0.05, precurvature=10.0, youngs_modulus=60e9)
    with pytest.raises(ValueError, match=r"tubes\[0\] \(a\)\.outer_diameter \[m\] = -0.001: must be positive"):
        cannula.Tube("a", outer_diameter=-1e-3, **kw)
    with pytest.raises(ValueError, match=r"youngs_modulus = 0: must be a positive number \[Pa\]"):
        cannula.Tube("a", outer_diameter=1e-3, **{**kw, "youngs_modulus": 0.0})
    outer = cannula.Tube("outer", outer_diameter=1e-3, **kw)
    with pytest.raises(ValueError, match=r"does not fit inside tube 0 \(outer\)"):
        cannula.Robot([outer, cannula.Tube("inner", outer_diameter=0.9e-3, **{**kw, "inner_diameter": 0.2e-3})])
    with pytest.raises(TypeError):
        cannula.Tube("a", outer_diameter="wide", **kw)


def test_scene_errors_are_the_cli_errors(cli, tmp_path):
    text = cannula.Scene.load("full-overlap")
    bad = tmp_path / "bad.toml"
    src = open(os.path.join(os.path.dirname(__file__), "../../../scenes/full-overlap.toml")).read()
    bad.write_text(src.replace("outer_diameter_mm = 2.39", "outer_diameter_mm = -2.39", 1))
    with pytest.raises(ValueError) as e:
        cannula.Scene.load(bad)
    want = subprocess.run([cli, "solve", str(bad)], capture_output=True, text=True)
    assert want.returncode == 1
    assert want.stderr.strip() == f"error: {e.value}"
    assert "outer_diameter_mm" in str(e.value) and "-2.39" in str(e.value)
    with pytest.raises(OSError, match="no such scene file"):
        cannula.Scene.load(tmp_path / "missing.toml")
    with pytest.raises(ValueError, match=r"<string>: invalid scene"):
        cannula.Scene.from_toml("[robot\n")
    del text


def test_outputs_never_replace_inputs(tmp_path):
    src = open(os.path.join(os.path.dirname(__file__), "../../../scenes/full-overlap.toml")).read()
    scene_file = tmp_path / "s.toml"
    scene_file.write_text(src)
    s = cannula.Scene.load(scene_file)
    with pytest.raises(ValueError, match="refusing to replace an input"):
        s.render(scene_file)
    assert scene_file.read_text() == src
    with pytest.raises(OSError, match="does not exist"):
        s.render(tmp_path / "no" / "such" / "dir.rrd")


def test_a_panic_is_an_exception():
    with pytest.raises(BaseException, match="a deliberate panic"):
        cannula._cannula._panic()
    # The interpreter lives on.
    assert cannula.scene_names()


def test_ctrl_c_stops_a_long_batch_within_a_second():
    prog = textwrap.dedent(
        """
        import sys, time, numpy as np, cannula
        s = cannula.Scene.load("three-tube"); a, b = s.configurations()
        n = 2_000_000
        alpha = a[0] + np.cumsum(np.full((n, 3), 1e-4), axis=0)
        print("start", flush=True)
        try:
            s.robot.batch(alpha, b[0])
        except KeyboardInterrupt:
            print("interrupted", time.monotonic(), flush=True)
            sys.exit(3)
        """
    )
    p = subprocess.Popen([sys.executable, "-c", prog], stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "start"
    time.sleep(2.0)
    sent = time.monotonic()
    p.send_signal(signal.SIGINT)
    line = p.stdout.readline().split()
    assert p.wait(timeout=10) == 3
    assert line[0] == "interrupted"
    assert float(line[1]) - sent < 1.0
