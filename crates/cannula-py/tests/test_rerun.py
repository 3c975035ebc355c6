"""Rerun from Python: the command line's recording, and one robot in the user's own recording."""
import subprocess

import numpy as np
import pytest

import cannula
import cannula.rerun

rr = pytest.importorskip("rerun")


def rerun_cli():
    import pathlib

    import rerun_cli

    return str(pathlib.Path(rerun_cli.__file__).parent / "rerun")


def test_render_is_the_cli_recording(cli, tmp_path):
    for name in ["full-overlap", "tip-load"]:
        py = tmp_path / f"{name}-py.rrd"
        cannula.Scene.load(name).render(py)
        want = tmp_path / f"{name}-cli.rrd"
        subprocess.run([cli, "render", name, "-o", str(want)], check=True, capture_output=True)
        subprocess.run([rerun_cli(), "rrd", "compare", "--unordered", str(py), str(want)], check=True)


def test_robot_in_the_users_recording(tmp_path):
    scene = cannula.Scene.load("three-tube")
    a, b = scene.configurations()
    eq = next(e for e in scene.robot.solve(a[0], b[0]) if e.selected)
    path = tmp_path / "mine.rrd"
    rec = rr.RecordingStream("my_experiment", recording_id="mine")
    rec.save(str(path))
    rr.log("camera/points", rr.Points3D([[0, 0, 0]]), recording=rec)
    rec.set_time("frame", sequence=1)
    cannula.rerun.log_equilibrium("world/robot", eq, scene.robot, recording=rec)
    rec.flush()
    del rec
    from rerun.experimental import RrdReader

    reader = RrdReader(str(path))
    strips = {}
    paths = set()
    for ch in reader.stream().to_chunks():
        rb = ch.to_record_batch()
        paths.add(str(ch.entity_path))
        if "LineStrips3D:strips" in rb.schema.names:
            strips[str(ch.entity_path)] = rb.column("LineStrips3D:strips").to_pylist()
    names = [t.name for t in scene.robot.tubes]
    assert {f"/world/robot/tubes/{n}" for n in names} <= paths
    assert {"/world/robot/tip", "/world/robot/tip_frame", "/world/robot/label", "/camera/points"} <= paths
    # The innermost tube's line ends at the tip; the outermost at its own tip.
    inner = np.array(strips[f"/world/robot/tubes/{names[-1]}"][0][0])
    assert np.max(np.abs(inner[-1] - eq.tip_position)) < 1e-6
    k = np.searchsorted(eq.shape["s"], eq.shape["tube_tips"][0], side="right") - 1
    outer = np.array(strips[f"/world/robot/tubes/{names[0]}"][0][0])
    assert np.max(np.abs(outer[-1] - eq.shape["position"][k])) < 1e-6
