"""Type stubs of capsule_lbm (the native module capsule_lbm._native, re-exported)."""

import os
from typing import Any, Dict, List, Mapping, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str
SNAPSHOT_VERSION: int
SCENE_KEYS: List[str]
"""The scene keys (docs/scenes.md)."""
OUTPUTS: List[str]
"""The output names in table order."""
EMBEDDED_DEFAULT_SCENE: str
"""JSON text of the scene used when Simulation() gets None."""

class UnstableError(RuntimeError):
    """The run blew up or left the method's range; the message is the watchdog's reason.

    The simulation refuses every later step with this error; its observables keep the last
    good values (never NaN)."""

class Simulation:
    """A capsule in shear or pipe flow; the same solver as the CLI, the C ABI and the FMU.

    ``scene`` is a dict (written to JSON with Python's json module), a JSON string, or None
    for the embedded default. Invalid scenes raise ValueError naming the key and its range.
    The GIL is released while a simulation is built and while it steps.
    """

    def __init__(self, scene: Union[Mapping[str, Any], str, None] = None) -> None: ...
    @staticmethod
    def from_state(state: bytes) -> "Simulation":
        """Rebuild a simulation from :meth:`state` bytes; it continues bit for bit."""
    def state(self) -> bytes:
        """Full solver state (versioned; the FMU's serialised state)."""
    def __reduce__(self) -> Tuple[Any, Tuple[bytes]]: ...

    def step(self, dt: float) -> None:
        """Advance scene time t* by ``dt`` in whole lattice steps (remainder carried).

        Raises ValueError for NaN/inf/negative dt, UnstableError on a blow-up, and
        KeyboardInterrupt on Ctrl-C (signals are checked between lattice steps; the steps
        done are kept and the time matches them)."""
    def run_steps(self, n: int) -> None:
        """Run ``n`` lattice steps. Raises ValueError for n < 0, UnstableError on a blow-up,
        KeyboardInterrupt on Ctrl-C (as ``step``)."""
    def set_wall_velocity(self, ratio: float) -> None:
        """Wall speed as a ratio of the nominal u_w (shear). ValueError for NaN or out of range."""
    def set_pressure_drop(self, ratio: float) -> None:
        """Pressure drop as a ratio of the nominal Δp (pipe). ValueError for NaN or out of range."""

    # BEGIN GENERATED outputs (capsule-lbm docs; from src/interface/mod.rs)
    @property
    def time(self) -> float:
        """Scene time t* since the drive started [t*]."""
    @property
    def steps(self) -> int:
        """Lattice steps since the drive started."""
    @property
    def D_xz(self) -> float:
        """Taylor deformation parameter D_xz = (L - B)/(L + B) in the x-z plane (0 without a body)."""
    @property
    def inclination(self) -> float:
        """Inclination of the body's major axis to x in the x-z plane [rad]."""
    @property
    def centroid(self) -> Tuple[float, float, float]:
        """Body centroid x/Lx (unwrapped across the periodic boundary; 0.5 without a body); Body centroid y/Ly (0.5 without a body); Body centroid z/Lz (0.5 without a body)."""
    @property
    def area(self) -> float:
        """Membrane area A/A0 (1 without a body)."""
    @property
    def volume(self) -> float:
        """Enclosed volume V/V0 (1 without a body)."""
    @property
    def max_velocity(self) -> float:
        """Largest fluid speed |u| over the lattice at the last step [dx/dt]."""
    @property
    def marker(self) -> Tuple[float, float, float]:
        """Marker particle x (the vertex that starts on top), lattice coordinates; Marker particle y, lattice coordinates; Marker particle z, lattice coordinates [dx]."""
    @property
    def phi_total(self) -> Optional[float]:
        """Total order parameter phi over the fluid (absent without the phase field)."""
    @property
    def volume_added(self) -> float:
        """Volume put back by the volume correction since the start, over V0 (the coupling's leak; 0 when the correction is off)."""
    # END GENERATED outputs
    @staticmethod
    def output_names() -> List[str]:
        """The output names in table order (vectors by their components: centroid_x, ...)."""
    def _panic_for_test(self) -> None:
        """Panics inside the host boundary (for tests): raises RuntimeError; the simulation then refuses every call."""
    @staticmethod
    def resolve(scene: Union[Mapping[str, Any], str, None] = None) -> Dict[str, Any]:
        """The resolved scene of ``scene`` without building a simulation: the derived numbers and
        ``config`` with every key explicit. Scenes resolving to the same numbers give equal dicts."""
    @property
    def scene(self) -> Dict[str, Any]:
        """The resolved scene: the given config and every derived number."""
    @property
    def inputs(self) -> Dict[str, float]:
        """Current inputs {"wall_velocity": ratio, "pressure_drop": ratio}."""
    @property
    def fault(self) -> Optional[str]:
        """The watchdog's reason if the run has stopped, else None."""
    @property
    def field_shape(self) -> Tuple[int, int, int]:
        """(nx, ny, nz) of the field arrays, wall nodes included."""
    def counters(self) -> Dict[str, float]:
        """Seconds per stage ("moving", "fluid", "forces", "measuring"), "steps", and parts of
        the stages: "interpolation" (of "moving"), "contact", "membrane", "spreading" (of "forces")."""

    @property
    def body_count(self) -> int:
        """The number of bodies (0 for a fluid-only scene), in the order of the scene's `bodies`."""
    def bodies(self) -> List[Dict[str, Any]]:
        """Every body's outputs, one dict per body (D_xz, inclination, centroid tuple, area, volume, volume_added)."""
    def vertices(self, body: int = 0) -> npt.NDArray[np.float64]:
        """Body `body`'s vertex positions, shape (N, 3), float64, a copy."""
    def moduli(self, body: int = 0) -> Dict[str, float]:
        """Body `body`'s small-strain surface moduli: G_s, K_s and the Poisson ratio ν_s."""
    def triangles(self, body: int = 0) -> npt.NDArray[np.int64]:
        """Body `body`'s vertex indices, shape (M, 3), int64, a copy; outward orientation."""
    def velocity(self) -> npt.NDArray[np.float64]:
        """Velocity at every real node, shape (nx, ny, nz, 3), float64, a copy."""
    def pressure(self) -> npt.NDArray[np.float64]:
        """Pressure at every real node, shape (nx, ny, nz), float64, lattice units, a copy."""
    def phi(self) -> Optional[npt.NDArray[np.float64]]:
        """φ at every real node, shape (nx, ny, nz), float64 copy, or None."""
    def viscosity(self) -> npt.NDArray[np.float64]:
        """Viscosity mu at every real node, shape (nx, ny, nz), float64 copy (eta nu in fluid B)."""
    def slice_y(
        self, j: int
    ) -> Tuple[npt.NDArray[np.float64], Optional[npt.NDArray[np.float64]]]:
        """Plane y = j: velocity (nx, nz, 3) and φ (nx, nz) or None, float64 copies."""
    def sample_velocity(self, x: float, y: float, z: float) -> Tuple[float, float, float]:
        """Velocity at a point (lattice coordinates), trilinear."""

    def trace_open(
        self,
        path: Union[str, "os.PathLike[str]"],
        *,
        mesh_interval: Optional[float] = ...,
        slice_interval: Optional[float] = ...,
        flush_interval_s: Optional[float] = ...,
    ) -> None:
        """Start an MCAP trace at ``path``. ValueError for bad options, OSError for I/O."""
    def trace_close(self) -> None:
        """Stop recording and close the trace (no-op if none). OSError for I/O."""
    def write_vtk(self, dir: Union[str, "os.PathLike[str]"], index: int) -> List["os.PathLike[str]"]:
        """Write VTK frame ``index`` (fluid .vti, a .vtp per membrane, run.pvd updated) into ``dir``.

        Returns the paths written. ValueError for index outside 0..999999, OSError naming the path."""
