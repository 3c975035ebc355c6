"""Type stubs of the compiled module ``cannula._cannula`` (re-exported by ``cannula``).

Units are SI: lengths [m], angles [rad], curvatures [1/m], moduli [Pa], forces [N], moments
[N·m], energies [J]. Positions are in the plate frame (origin at the constraint plate, z along
the insertion). Tubes are listed outermost first.
"""
from __future__ import annotations

from os import PathLike
from typing import Any, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

_Floats = Union[npt.ArrayLike, Sequence[float]]
_Path = Union[str, PathLike[str]]
_F64 = npt.NDArray[np.float64]

__version__: str
#: Names of the ``follow`` codes of a batch row (index = code).
FOLLOW: list[str]
#: Model names: ``bending_only``, ``transmission_torsion``, ``bending_torsion``.
MODELS: list[str]

class Tube:
    """One precurved tube: a straight part then a circular arc (SI units)."""

    def __init__(
        self,
        name: str,
        *,
        outer_diameter: float,
        inner_diameter: float,
        straight_length: float,
        curved_length: float,
        precurvature: float,
        youngs_modulus: float,
        poisson_ratio: float = 0.3,
        shear_modulus: Optional[float] = None,
        precurvature_angle: float = 0.0,
        precurvature_torsion: float = 0.0,
        onset_width: float = 0.0,
    ) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def outer_diameter(self) -> float:
        """[m]"""
    @property
    def inner_diameter(self) -> float:
        """[m]"""
    @property
    def straight_length(self) -> float:
        """[m]"""
    @property
    def curved_length(self) -> float:
        """[m]"""
    @property
    def precurvature(self) -> float:
        """κ [1/m]"""
    @property
    def length(self) -> float:
        """[m]"""
    @property
    def bending_stiffness(self) -> float:
        """EI [N·m²]"""
    @property
    def torsional_stiffness(self) -> float:
        """GJ [N·m²]"""

class Equilibrium:
    """One equilibrium of one model (arrays in SI units)."""

    model: str
    method: str
    selected: bool
    stable: bool
    stability_measure: float
    min_stability_measure: float
    energy: float
    converged: bool
    residual: float
    iterations: int
    tip_angles: _F64
    """(n,) [rad]"""
    tip_position: _F64
    """(3,) [m]"""
    tip_frame: _F64
    """(3, 3), columns x, y, tangent"""
    shape: Optional[dict[str, _F64]]
    """s (K,) [m], position (K, 3) [m], frame (K, 3, 3), phi (K,) [rad], psi (n, K) [rad],
    dpsi (n, K) [rad/m], curvature (K, 2) [1/m], tube_tips (n,) [m]"""
    jacobian_alpha: Optional[_F64]
    """(6, n) ∂(tip position, rotation)/∂α under loads"""
    jacobian_beta: Optional[_F64]
    """(6, n) ∂(tip position, rotation)/∂β under loads"""
    compliance: Optional[_F64]
    """(6, 6) ∂(tip pose)/∂(F, M) under loads"""
    base_force: Optional[_F64]
    """(3,) [N]"""
    base_moment: Optional[_F64]
    """(3,) [N·m]"""

class TipResult:
    """The tip of one warm ``Follower.solve``."""

    @property
    def tip_position(self) -> _F64:
        """(3,) [m]"""
    @property
    def tip_frame(self) -> _F64:
        """(3, 3)"""
    @property
    def tip_angles(self) -> _F64:
        """(n,) [rad]"""
    @property
    def energy(self) -> float:
        """[J]"""
    @property
    def stable(self) -> bool: ...
    @property
    def min_stability_measure(self) -> float: ...
    @property
    def converged(self) -> bool: ...
    @property
    def residual(self) -> float:
        """[rad]"""
    @property
    def iterations(self) -> int: ...
    @property
    def follow(self) -> str:
        """started, continued, restarted or lost"""

class Follower:
    """Warm solves one configuration at a time along the stable branch."""

    def solve(self, alpha: _Floats, beta: _Floats) -> TipResult:
        """alpha (n,) [rad], beta (n,) [m]"""
    @property
    def step(self) -> float:
        """The integration step [m]."""

class Robot:
    """Nested tubes, outermost first, with the solver options."""

    def __init__(self, tubes: Sequence[Tube], *, max_step: float = 2.5e-4, closed_form: bool = True) -> None: ...
    @property
    def tubes(self) -> list[Tube]: ...
    def __len__(self) -> int: ...
    def solve(
        self,
        alpha: _Floats,
        beta: _Floats,
        model: str = "bending_torsion",
        *,
        force: Optional[_Floats] = None,
        moment: Optional[_Floats] = None,
        shape: bool = True,
    ) -> list[Equilibrium]:
        """Every equilibrium at one configuration: alpha (n,) [rad], beta (n,) [m]; force (3,) [N],
        moment (3,) [N·m] at the tip select the loaded model."""
    def batch(
        self,
        alpha: _Floats,
        beta: _Floats,
        *,
        accuracy: float = 1e-9,
        shape: bool = False,
        parallel: bool = True,
        force: Optional[_Floats] = None,
        moment: Optional[_Floats] = None,
    ) -> dict[str, Any]:
        """Rows along the stable branch: alpha, beta (N, n) or (n,); tip accuracy [m]; force (3,)
        [N], moment (3,) [N·m] at the tip select the loaded model (and add base_force, base_moment)."""
    def sweep(self, alpha: _Floats, beta: _Floats, *, input: str, tube: int, values: _Floats) -> dict[str, Any]:
        """One actuator (``input`` "alpha" [rad] or "beta" [m] of ``tube``) through ``values``."""
    def follower(self, alpha: _Floats, beta: _Floats, *, accuracy: float = 1e-9) -> Follower: ...
    def reach(
        self,
        target: _Floats,
        *,
        direction: Optional[_Floats] = None,
        weight: float = 0.0,
        margin: float = 0.05,
        strokes: Optional[Sequence[tuple[float, float]]] = None,
        force: Optional[_Floats] = None,
        moment: Optional[_Floats] = None,
        accuracy: float = 1e-10,
    ) -> dict[str, Any]:
        """Inverse kinematics: target (3,) [m], direction (3,), weight [m/rad], strokes [(lo, hi)] [m]."""
    def follow(
        self,
        targets: _Floats,
        alpha: _Floats,
        beta: _Floats,
        *,
        margin: float = 0.05,
        strokes: Optional[Sequence[tuple[float, float]]] = None,
        force: Optional[_Floats] = None,
        moment: Optional[_Floats] = None,
        accuracy: float = 1e-10,
        steps_per_target: Optional[int] = None,
    ) -> dict[str, Any]:
        """A path of tip targets (N, 3) [m] followed from alpha, beta (n,) on one stable branch."""

class Scene:
    """A validated scene (file, TOML text or embedded)."""

    @staticmethod
    def load(path: Optional[_Path] = None, *, max_file_mib: int = ...) -> Scene: ...
    @staticmethod
    def from_toml(text: str, directory: Optional[_Path] = None, *, max_file_mib: int = ...) -> Scene: ...
    @property
    def name(self) -> str: ...
    @property
    def robot(self) -> Robot: ...
    @property
    def models(self) -> list[str]: ...
    def configurations(self) -> tuple[_F64, _F64]:
        """(alpha (N, n) [rad], beta (N, n) [m])"""
    def report_json(self, *, shape: bool = False) -> str: ...
    def report(self, *, shape: bool = False) -> dict[str, Any]: ...
    def render(
        self,
        output: Optional[_Path] = None,
        *,
        spawn: bool = False,
        connect: Optional[str] = None,
        until_step: Optional[int] = None,
        recording_id: Optional[str] = None,
    ) -> None: ...
    def sample(
        self,
        output: _Path,
        *,
        count: Optional[int] = None,
        grid: Optional[int] = None,
        seed: int = 1,
        shard: tuple[int, int] = (0, 1),
        alpha_deg: tuple[float, float] = (-180.0, 180.0),
        beta_span_mm: float = 0.0,
        design: Sequence[str] = (),
        equilibria: bool = False,
        snap_check: bool = False,
        accuracy_m: float = 1e-9,
        recording: Optional[_Path] = None,
    ) -> PathLike[str]: ...

def scene_names() -> list[str]: ...
def tube_color(i: int) -> tuple[int, int, int]: ...
def model_color(model: str) -> tuple[int, int, int]: ...
