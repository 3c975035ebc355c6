"""cannula: shapes of concentric-tube robots (active cannulas) with the mechanics of Rucker &
Webster (2008) — every equilibrium with its stability, loads, sweeps with their snaps, batches
along the stable branch — as numpy arrays in SI units (m, rad, N, J), and the command line's
Rerun recordings and Parquet studies.

>>> import numpy as np, cannula
>>> scene = cannula.Scene.load("full-overlap")          # an embedded scene (or a file path)
>>> robot = scene.robot
>>> eqs = robot.solve([0.0, np.pi / 2], [-0.1, -0.1])   # α [rad], β [m], outermost first
>>> best = next(e for e in eqs if e.selected)
>>> best.stable, best.converged, best.shape["position"].shape[1]
(True, True, 3)
"""
from ._cannula import (
    FOLLOW,
    MODELS,
    Equilibrium,
    Follower,
    Robot,
    Scene,
    TipResult,
    Tube,
    __version__,
    scene_names,
)

__all__ = [
    "FOLLOW",
    "MODELS",
    "Equilibrium",
    "Follower",
    "Robot",
    "Scene",
    "TipResult",
    "Tube",
    "__version__",
    "scene_names",
    "follow_names",
]


def follow_names(codes):
    """The ``follow`` codes of a batch (int8 array) as an array of names (see ``FOLLOW``)."""
    import numpy as np

    return np.asarray(FOLLOW)[np.asarray(codes)]
