"""One solved robot in your own Rerun recording (rerun-sdk 0.36.3), beside your other data.

``cannula.Scene.render`` writes the command line's whole recording (views, plots, camera); this
module logs just the robot of one ``Equilibrium`` under an entity path you choose, in metres in
the plate frame (z along the insertion, the command line's Z-up world), with the recordings'
tube colours:

- ``<path>/tubes/<name>``: the part of each tube that shows, from the tip of the tube around it
  (the outermost: from the plate) to its own tip, a line of the tube's outer radius;
- ``<path>/tip``: the tip, and ``<path>/tip_frame``: the Bishop frame there (x, y, tangent);
- ``<path>/label``: the model, energy, stability and convergence as text.
"""
from __future__ import annotations

import numpy as np

from ._cannula import tube_color

#: Length of the tip-frame arrows as a fraction of the backbone's length.
FRAME_FRACTION = 0.08


def log_equilibrium(entity_path, eq, robot, *, recording=None, static=False):
    """Logs the robot of ``eq`` (an ``Equilibrium`` with its shape, of ``robot``) under
    ``entity_path`` into ``recording`` (default: the current recording) at the current time
    (``static=True``: for all times)."""
    import rerun as rr

    if eq.shape is None:
        raise ValueError("eq.shape = None: solve with shape=True to log a robot")
    shape = eq.shape
    s, p = shape["s"], shape["position"]
    tips = shape["tube_tips"]
    base = entity_path.rstrip("/")
    for i, tube in enumerate(robot.tubes):
        start = tips[i - 1] if i > 0 else -np.inf
        shown = p[(s >= start - 1e-12) & (s <= tips[i] + 1e-12)]
        rr.log(
            f"{base}/tubes/{tube.name}",
            rr.LineStrips3D([shown], radii=[tube_radius(tube)], colors=[tube_color(i)]),
            recording=recording,
            static=static,
        )
    tip = eq.tip_position
    rr.log(f"{base}/tip", rr.Points3D([tip], radii=[0.6 * tube_radius(robot.tubes[-1]) + 1e-4]), recording=recording, static=static)
    length = FRAME_FRACTION * float(s[-1])
    frame = eq.tip_frame
    rr.log(
        f"{base}/tip_frame",
        rr.Arrows3D(
            origins=np.repeat(tip[None, :], 3, axis=0),
            vectors=length * frame.T,
            colors=[(230, 80, 80), (80, 200, 80), (80, 120, 240)],
            labels=["x", "y", "tangent"],
        ),
        recording=recording,
        static=static,
    )
    rr.log(
        f"{base}/label",
        rr.TextDocument(
            f"{eq.model}: tip [{tip[0] * 1e3:.2f}, {tip[1] * 1e3:.2f}, {tip[2] * 1e3:.2f}] mm, energy {eq.energy:.4e} J, "
            f"{'stable' if eq.stable else 'UNSTABLE'}, {'converged' if eq.converged else 'NOT converged'} "
            f"(residual {eq.residual:.1e}, {eq.iterations} iterations)"
        ),
        recording=recording,
        static=static,
    )


def tube_radius(tube) -> float:
    """A tube's outer radius [m]."""
    return 0.5 * tube.outer_diameter


def eye_controls(*positions, direction=(1.0, -1.4, 0.5)):
    """A 3D view's camera (``rerun.blueprint.EyeControls3D``) that frames the points
    ``positions`` (arrays (K, 3) [m], e.g. ``eq.shape["position"]`` of every frame): looking at
    their bounding box's centre from ``direction``, Z up, far enough to see the whole box."""
    import rerun.blueprint as rrb

    pts = np.concatenate([np.asarray(q, dtype=float).reshape(-1, 3) for q in positions])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    centre, radius = 0.5 * (lo + hi), 0.5 * float(np.linalg.norm(hi - lo)) + 1e-3
    d = np.asarray(direction, dtype=float)
    eye = centre + 2.4 * radius * d / np.linalg.norm(d)
    return rrb.EyeControls3D(position=eye, look_target=centre, eye_up=[0.0, 0.0, 1.0])
