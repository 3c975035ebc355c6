"""cannula's robot in your own Rerun recording, beside your own data (README, "From Python").

The inner tube of the embedded three-tube scene turns half a turn over 19 frames; each frame
logs the solved robot under ``lab/robot`` with ``cannula.rerun.log_equilibrium``, and beside it
what an experiment would have: a tracked tip marker with 0.3 mm noise and the tracker's error
as a plot. Writes ``OUT.rrd`` (default ``my-experiment.rrd``).

    python crates/cannula-py/examples/own_recording.py OUT.rrd
"""
import sys

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

import cannula
import cannula.rerun

out = sys.argv[1] if len(sys.argv) > 1 else "my-experiment.rrd"
rec = rr.RecordingStream("my-experiment", recording_id="my-experiment")
rec.save(out)
rec.log("lab", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)

scene = cannula.Scene.load("three-tube")
robot = scene.robot
alpha0, beta0 = scene.configurations()
shapes = []
noise = np.random.default_rng(1).normal(scale=3e-4, size=(19, 3))  # the tracker's noise [m]
for k, turn in enumerate(np.linspace(0.0, np.pi, 19)):
    rec.set_time("frame", sequence=k)
    alpha = alpha0[0].copy()
    alpha[2] = turn
    eq = next(e for e in robot.solve(alpha, beta0[0]) if e.selected)
    cannula.rerun.log_equilibrium("lab/robot", eq, robot, recording=rec)
    shapes.append(eq.shape["position"])
    tracked = eq.tip_position + noise[k]
    rec.log("lab/tracker", rr.Points3D([tracked], radii=[6e-4], colors=[(255, 200, 0)], labels=["tracker"]))
    rec.log("tracker_error_mm", rr.Scalars(1e3 * np.linalg.norm(tracked - eq.tip_position)))

rec.send_blueprint(
    rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(
                origin="lab", name="robot and tracker (m)", eye_controls=cannula.rerun.eye_controls(*shapes)
            ),
            rrb.Vertical(
                rrb.TimeSeriesView(origin="tracker_error_mm", name="tracker error (mm)"),
                rrb.TextDocumentView(origin="lab/robot/label", name="solution"),
            ),
            column_shares=[3, 2],
        ),
        collapse_panels=True,
    )
)
