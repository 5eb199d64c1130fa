"""Tests of the Python module `capsule_lbm`.

Run by tests/run_all.sh after `pip install .` into .venv; by hand:

    .venv/bin/python -m pip install -q . && .venv/bin/python -m pytest -q tests/python/test_python.py

The C ABI and FMU comparisons skip, with the reason, when those artifacts are not built.
"""

import ctypes
import json
import math
import os
import pickle
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import capsule_lbm
from capsule_lbm import Simulation, UnstableError

ROOT = Path(__file__).resolve().parents[2]
TARGET = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))

# Small and fast: 24×16×24 lattice, R = 4, 66 vertices, 1600 lattice steps per unit t*.
SMALL = {"scene": "shear", "radius": 4, "domain": [24, 16, 24], "G": 0.1, "Re": 0.1, "nu": 0.1, "mesh_level": 2}
# dt with a whole number of lattice steps that is exact in binary (0.03125 · 1600 = 50).
DT = 0.03125


def observables(sim):
    """Every scalar observable, for exact comparisons."""
    return (sim.time, sim.steps, sim.D_xz, sim.inclination, sim.centroid, sim.area, sim.volume,
            sim.max_velocity, sim.marker)


def mesh_area_volume(v, t):
    """Area (sum of triangle areas) and enclosed volume (divergence theorem) in numpy."""
    a, b, c = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
    cross = np.cross(b - a, c - a)
    area = 0.5 * np.linalg.norm(cross, axis=1).sum()
    volume = np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0
    return area, volume


# --- the embedded default and the physics seen through the module ---------------------------

def test_embedded_default_runs_and_deforms():
    sim = Simulation()
    assert sim.scene["config"]["radius"] == json.loads(capsule_lbm.EMBEDDED_DEFAULT_SCENE)["radius"]
    assert sim.time == 0.0 and sim.steps == 0
    assert sim.inputs == {"wall_velocity": 1.0, "pressure_drop": 0.0}
    # The default grid is large (10R x 5R x 10R), so only a short start-up here: the shear
    # reaches the body from the walls and D_xz starts to grow.
    history = []
    for _ in range(3):
        sim.step(0.05)
        history.append(sim.D_xz)
    assert sim.time == pytest.approx(0.15, abs=1e-12)
    assert 0.0 < history[0] < history[1] < history[2] < 0.1, history
    assert history[2] > 1e-4, history


def test_dxz_grows_under_shear():
    sim = Simulation(SMALL)
    assert abs(sim.D_xz) < 1e-12  # a sphere
    history = []
    for _ in range(4):
        sim.step(DT)
        history.append(sim.D_xz)
    assert sim.steps == 200 and sim.time == 4 * DT
    assert all(b > a for a, b in zip([0.0] + history, history)), history
    assert 0.01 < history[-1] < 0.3
    # Early in a start-up from rest the major axis sits near 45°, and the body stays centred.
    assert 0.6 < sim.inclination < math.pi / 4 + 0.1
    assert sim.centroid == pytest.approx((0.5, 0.5, 0.5), abs=1e-6)
    assert sim.volume == pytest.approx(1.0, abs=0.02)
    # Reversed walls: the fluid decelerates, so D_xz grows more slowly than at full drive.
    twin = Simulation(SMALL)
    twin.step(4 * DT)
    assert observables(twin) == observables(sim)  # same scene, same run
    sim.set_wall_velocity(-1.0)
    twin.step(DT)
    sim.step(DT)
    assert sim.D_xz < twin.D_xz


# --- equality with the C ABI and the FMU -----------------------------------------------------

def load_c_abi():
    path = TARGET / "release" / "libcapsule_lbm.so"
    if not path.exists():
        pytest.skip(f"{path} is not built (cargo build --release)")
    lib = ctypes.CDLL(str(path))
    if not hasattr(lib, "capsule_init"):
        pytest.skip(f"{path} has no symbol capsule_init: the C ABI is not in this build")
    P = ctypes.c_void_p
    D = ctypes.POINTER(ctypes.c_double)
    lib.capsule_init.argtypes = [ctypes.c_char_p, ctypes.POINTER(P), ctypes.c_char_p, ctypes.c_size_t]
    lib.capsule_init.restype = ctypes.c_int32
    lib.capsule_free.argtypes = [P]
    lib.capsule_free.restype = None
    lib.capsule_last_error.argtypes = [P]
    lib.capsule_last_error.restype = ctypes.c_char_p
    for name in ("capsule_do_step", "capsule_set_wall_velocity"):
        getattr(lib, name).argtypes = [P, ctypes.c_double]
        getattr(lib, name).restype = ctypes.c_int32
    for name in ("capsule_get_time", "capsule_get_dxz", "capsule_get_inclination", "capsule_get_area",
                 "capsule_get_volume", "capsule_get_centroid"):
        getattr(lib, name).argtypes = [P, D]
        getattr(lib, name).restype = ctypes.c_int32
    return lib


def test_step_by_step_equals_c_abi():
    lib = load_c_abi()
    err = ctypes.create_string_buffer(1024)
    handle = ctypes.c_void_p()
    scene = json.dumps(SMALL)
    rc = lib.capsule_init(scene.encode(), ctypes.byref(handle), err, len(err))
    assert rc == 0, err.value.decode()

    def check(fn, *args):
        rc = fn(handle, *args)
        assert rc == 0, lib.capsule_last_error(handle).decode()

    def get(name):
        x = ctypes.c_double()
        check(getattr(lib, name), ctypes.byref(x))
        return x.value

    try:
        sim = Simulation(scene)
        for i in range(4):
            if i == 2:
                check(lib.capsule_set_wall_velocity, 0.5)
                sim.set_wall_velocity(0.5)
            check(lib.capsule_do_step, DT)
            sim.step(DT)
            c = (ctypes.c_double * 3)()
            check(lib.capsule_get_centroid, c)
            got = (get("capsule_get_time"), get("capsule_get_dxz"), get("capsule_get_inclination"),
                   tuple(c), get("capsule_get_area"), get("capsule_get_volume"))
            want = (sim.time, sim.D_xz, sim.inclination, sim.centroid, sim.area, sim.volume)
            assert got == want, f"step {i}: C ABI {got} != Python {want}"
    finally:
        lib.capsule_free(handle)


FMU = TARGET / "fmu" / "capsule_lbm.fmu"


def test_step_by_step_equals_fmu(tmp_path):
    if not FMU.exists():
        pytest.skip(f"{FMU} is not built (cargo fmu)")
    fmpy = pytest.importorskip("fmpy", reason="fmpy is not installed in this venv (tests/requirements.txt)")
    from fmpy.fmi2 import FMU2Slave

    md = fmpy.read_model_description(str(FMU))
    var = {v.name: v for v in md.modelVariables}
    unzipped = fmpy.extract(str(FMU), unzipdir=str(tmp_path / "fmu"))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName="python-compare")
    params = {"scene": "shear", "shape": "sphere", "radius": 4.0, "G": 0.1, "Re": 0.1, "nu": 0.1,
              "mesh_level": 2, "Lx": 24, "Ly": 16, "Lz": 24}
    outputs = ["D_xz", "inclination", "centroid_x", "centroid_y", "centroid_z", "area", "volume",
               "max_velocity"]
    fmu.instantiate()
    try:
        fmu.setupExperiment(startTime=0.0)
        for name, value in params.items():
            v = var[name]
            {"Real": lambda: fmu.setReal([v.valueReference], [float(value)]),
             "Integer": lambda: fmu.setInteger([v.valueReference], [int(value)]),
             "String": lambda: fmu.setString([v.valueReference], [value])}[v.type]()
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        sim = Simulation(SMALL)
        t = 0.0
        for i in range(4):
            if i == 2:
                fmu.setReal([var["wall_velocity"].valueReference], [0.5])
                sim.set_wall_velocity(0.5)
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=DT)
            t += DT
            sim.step(DT)
            got = fmu.getReal([var[n].valueReference for n in outputs])
            want = [sim.D_xz, sim.inclination, *sim.centroid, sim.area, sim.volume, sim.max_velocity]
            assert got == want, f"step {i}: FMU {got} != Python {want}"
        fmu.terminate()
    finally:
        fmu.freeInstance()


# --- state ------------------------------------------------------------------------------------

def test_state_round_trip_continues_bit_identically():
    a = Simulation(SMALL)
    a.step(DT)
    state = a.state()
    assert isinstance(state, bytes) and len(state) > 1000
    b = Simulation.from_state(state)
    c = pickle.loads(pickle.dumps(a))
    assert observables(b) == observables(a) == observables(c)
    for _ in range(2):
        for s in (a, b, c):
            s.step(DT)
        assert observables(b) == observables(a) == observables(c)
    assert np.array_equal(a.vertices(), b.vertices())
    assert np.array_equal(a.velocity(), b.velocity())
    assert b.state() == a.state()
    with pytest.raises(ValueError, match="snapshot"):
        Simulation.from_state(b"not a state")


# --- threads ------------------------------------------------------------------------------------

def run_and_record(scene, n=3):
    sim = Simulation(scene)
    out = []
    for _ in range(n):
        sim.step(DT)
        out.append((observables(sim), sim.vertices().tobytes()))
    return out


def test_two_threads_match_sequential_runs():
    scenes = [SMALL, dict(SMALL, G=0.2)]
    t0 = time.perf_counter()
    sequential = [run_and_record(s) for s in scenes]
    t_seq = time.perf_counter() - t0
    assert sequential[0] != sequential[1]  # different G, different runs

    results = [None, None]

    def worker(i):
        results[i] = run_and_record(scenes[i])

    threads = [threading.Thread(target=worker, args=(i,)) for i in range(2)]
    t0 = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    t_par = time.perf_counter() - t0
    assert results == sequential
    # Informational only (each simulation already uses every core): no timing assertion.
    print(f"two runs: sequential {t_seq:.2f} s, two threads {t_par:.2f} s")


def test_step_releases_the_gil():
    """While one thread steps, the main thread keeps running Python code: with the GIL held
    for the whole step, no main-thread timestamp could fall in the middle of the step."""
    sim = Simulation(SMALL)
    span = {}

    def worker():
        span["start"] = time.perf_counter()
        sim.run_steps(300)
        span["end"] = time.perf_counter()

    t = threading.Thread(target=worker)
    stamps = []
    t.start()
    while t.is_alive():
        stamps.append(time.perf_counter())
        time.sleep(0.0005)
    t.join()
    start, end = span["start"], span["end"]
    quarter = (end - start) / 4
    middle = [s for s in stamps if start + quarter < s < end - quarter]
    # With the GIL held for the whole step the main thread could not run at all in it (0);
    # one wake-up in the middle half is enough to show it is released.
    assert len(middle) >= 1, f"main thread never ran in the middle half of a {end - start:.3f} s step"


# --- errors -----------------------------------------------------------------------------------

@pytest.mark.parametrize("bad, key", [
    ({"G": -1.0}, "G"),
    ({"nu": 5.0}, "nu"),
    ({"radius": 4, "mesh_level": 99}, "mesh_level"),
    ({"viscosity_ratio": 0.0}, "viscosity_ratio"),
    ({"Gee": 0.1}, "Gee"),
    ({"G": float("nan")}, "G"),
    ({"domain": [24, float("inf"), 24]}, "domain[1]"),
])
def test_bad_scene_raises_value_error_naming_the_key(bad, key):
    with pytest.raises(ValueError) as e:
        Simulation(dict(SMALL, **bad))
    assert f"`{key}`" in str(e.value), str(e.value)


def test_bad_scene_types_and_json():
    with pytest.raises(ValueError, match="JSON"):
        Simulation('{"scene": "shear",')
    with pytest.raises(ValueError, match="scene"):
        Simulation({"scene": "vortex"})
    with pytest.raises(TypeError, match="dict, a JSON string or None"):
        Simulation(42)


def test_nan_and_out_of_range_inputs_are_refused():
    sim = Simulation(SMALL)
    before = observables(sim)
    for call, arg, key in [(sim.step, float("nan"), "dt"), (sim.step, float("inf"), "dt"), (sim.step, -1.0, "dt"),
                           (sim.set_wall_velocity, float("nan"), "wall_velocity"),
                           (sim.set_wall_velocity, 1e6, "wall_velocity"),
                           (sim.set_pressure_drop, float("nan"), "pressure_drop"),
                           (sim.run_steps, -1, "n"), (sim.slice_y, -1, "j"), (sim.slice_y, 10_000, "j")]:
        with pytest.raises(ValueError) as e:
            call(arg)
        assert key in str(e.value), str(e.value)
    assert observables(sim) == before
    assert sim.inputs == {"wall_velocity": 1.0, "pressure_drop": 0.0}


def test_unstable_scene_raises_unstable_error():
    # A periodic box under a body force Δp/Lx = 0.01 per step and nothing to stop it: the
    # uniform flow gains 0.01 each step and crosses the watchdog's bound 1.5·(0.1 + 0.5ν) =
    # 0.225 at step 23.
    sim = Simulation({"scene": "periodic", "shape": "none", "domain": [8, 8, 8], "nu": 0.1, "pressure_drop": 0.08})
    with pytest.raises(UnstableError) as e:
        sim.run_steps(100)
    assert isinstance(e.value, RuntimeError)
    reason = str(e.value)
    assert "step 23" in reason and "max |u|" in reason and sim.fault == reason
    # The observables keep the last good step's values.
    assert sim.steps == 22
    assert sim.max_velocity == pytest.approx(0.22, rel=1e-9)
    last = observables(sim)
    assert all(math.isfinite(x) for x in (sim.D_xz, sim.area, sim.volume, sim.max_velocity))
    with pytest.raises(UnstableError, match="stopped"):
        sim.step(DT)
    with pytest.raises(UnstableError, match="stopped"):
        sim.run_steps(1)
    assert observables(sim) == last
    assert "unstable" in repr(sim)


def test_too_stiff_membrane_is_refused_before_running():
    with pytest.raises(ValueError, match="K1"):
        Simulation(dict(SMALL, K1=0.5, G=None))


def test_trace_errors_are_os_and_value_errors(tmp_path):
    sim = Simulation(SMALL)
    with pytest.raises(OSError):
        sim.trace_open(tmp_path / "missing-dir" / "run.mcap")
    with pytest.raises(ValueError, match="bogus"):
        sim.trace_open(tmp_path / "run.mcap", bogus=1)
    sim.trace_close()  # no trace open: a no-op


def test_trace_writes_an_mcap_file(tmp_path):
    sim = Simulation(SMALL)
    path = tmp_path / "run.mcap"
    try:
        sim.trace_open(str(path), mesh_interval=DT)
    except OSError as e:
        if "not built" in str(e):
            pytest.skip(f"tracing is not in this build: {e}")
        raise
    sim.step(DT)
    sim.step(DT)
    sim.trace_close()
    data = path.read_bytes()
    assert data[:8] == b"\x89MCAP0\r\n" and data[-8:] == b"\x89MCAP0\r\n"


# --- arrays -----------------------------------------------------------------------------------

def test_mesh_arrays_shapes_dtypes_and_geometry():
    # Without the volume correction, so that V/V0 moves and the numpy check below is not 1 == 1.
    sim = Simulation({**SMALL, "volume_correction": False})
    v0, t = sim.vertices(), sim.triangles()
    assert v0.dtype == np.float64 and v0.ndim == 2 and v0.shape[1] == 3 and v0.flags.c_contiguous
    assert t.dtype == np.int64 and t.ndim == 2 and t.shape[1] == 3
    n, m = len(v0), len(t)
    assert (n, m) == (66, 128) and m == 2 * n - 4  # level-2 octahedron sphere; Euler's formula
    assert t.min() == 0 and t.max() == n - 1
    # The initial mesh is a sphere of radius R about the centre of the domain.
    r = np.linalg.norm(v0 - np.array([12.0, 8.0, 12.0]), axis=1)
    assert np.allclose(r, 4.0, rtol=1e-12)
    a0, vol0 = mesh_area_volume(v0, t)
    assert 0.85 * 4 * math.pi * 16 < a0 < 4 * math.pi * 16  # inscribed polyhedron
    assert 0.75 * 4 / 3 * math.pi * 64 < vol0 < 4 / 3 * math.pi * 64  # outward orientation: V > 0

    for _ in range(3):
        sim.step(DT)
    v = sim.vertices()
    assert not np.array_equal(v, v0)  # the copy taken earlier did not move with the mesh
    a, vol = mesh_area_volume(v, t)
    assert sim.area == pytest.approx(a / a0, rel=1e-12, abs=0)
    assert sim.volume == pytest.approx(vol / vol0, rel=1e-12, abs=0)
    assert abs(sim.area - 1.0) > 1e-6 and abs(sim.volume - 1.0) > 1e-9  # not trivially 1 == 1
    assert sim.volume_added == 0.0
    centroid = np.array(sim.centroid) * np.array([24, 16, 24])
    assert np.allclose(centroid, v.mean(axis=0), atol=0.05)


def test_volume_correction_holds_the_mesh_volume():
    plain = Simulation({**SMALL, "volume_correction": False})
    held = Simulation(SMALL)  # the default corrects
    t = held.triangles()
    _, vol0 = mesh_area_volume(held.vertices(), t)
    for _ in range(3):
        plain.step(DT)
        held.step(DT)
    _, vol = mesh_area_volume(held.vertices(), t)
    assert vol / vol0 == pytest.approx(1.0, abs=1e-12) and held.volume == pytest.approx(1.0, abs=1e-12)
    lost = 1.0 - plain.volume  # early in this run the leak is outward: lost < 0
    assert abs(lost) > 1e-9
    # what the correction put back (signed) is the leak the uncorrected run shows, to first order
    assert held.volume_added == pytest.approx(lost, rel=0.3)


def test_field_arrays_shapes_copies_and_walls():
    sim = Simulation({"scene": "shear", "shape": "none", "domain": [8, 4, 16], "wall_velocity": 0.01, "nu": 0.1})
    sim.run_steps(20)
    nx, ny, nz = sim.field_shape
    assert (nx, ny, nz) == (8, 4, 17)  # z walls: 16 + 1 nodes
    u = sim.velocity()
    assert u.shape == (nx, ny, nz, 3) and u.dtype == np.float64 and u.flags.c_contiguous
    assert sim.phi() is None and sim.phi_total is None
    # The wall nodes carry the wall velocity -u_w (z = 0) and +u_w (z = Lz).
    uw = sim.scene["wall_velocity"]
    assert np.all(u[:, :, 0, 0] == -uw) and np.all(u[:, :, -1, 0] == uw)
    assert sim.max_velocity == pytest.approx(np.linalg.norm(u[:, :, 1:-1], axis=-1).max(), rel=1e-12)
    us, ps = sim.slice_y(2)
    assert us.shape == (nx, nz, 3) and ps is None and np.array_equal(us, u[:, 2])
    u[...] = 1.0  # a copy: the simulation is unchanged
    assert np.array_equal(sim.slice_y(2)[0], us)
    p = sim.pressure()
    assert p.shape == (nx, ny, nz) and p.dtype == np.float64
    assert np.abs(p).max() < 1e-15  # plane Couette flow has a uniform pressure (0: the rest state's)

    with_phi = Simulation({"scene": "shear", "shape": "sphere", "radius": 3, "domain": [12, 8, 12],
                           "G": 0.2, "Re": 0.05, "nu": 0.1, "mesh_level": 1, "viscosity_ratio": 2.0,
                           "phase_field": "on", "equilibration_steps": 0})
    phi = with_phi.phi()
    assert phi.shape == with_phi.field_shape and phi.dtype == np.float64
    assert phi[6, 4, 6] > phi[0, 0, 1]  # inside the body versus the outer fluid
    u2, p2 = with_phi.slice_y(4)
    assert np.array_equal(p2, phi[:, 4, :]) and np.array_equal(u2, with_phi.velocity()[:, 4])


def test_moduli_are_the_laws_small_strain_moduli():
    scene = {"scene": "shear", "radius": 6, "Re": 0.1, "nu": 0.1, "mesh_level": 2}
    neo = Simulation({**scene, "membrane_law": "neo_hookean", "Ca": 0.1}).moduli()
    # Ca = μΓR/G_s with Γ = Re ν/R² (Re = ΓR²/ν) and μ = ν: G_s = Re ν²/(R Ca); K_s = 3 G_s.
    assert neo["G_s"] == pytest.approx(0.1 * 0.1**2 / (6 * 0.1), rel=1e-12)
    assert neo["K_s"] == pytest.approx(3 * neo["G_s"], rel=1e-12) and neo["poisson"] == pytest.approx(0.5)
    skalak = Simulation({**scene, "membrane_law": "skalak", "Ca": 0.1, "skalak_C": 10}).moduli()
    assert skalak["poisson"] == pytest.approx(10 / 11, rel=1e-12)  # ν_s = C/(1 + C)
    paper = Simulation({**scene, "G": 0.05}).moduli()
    assert paper["K_s"] > paper["G_s"] > 0 and paper["poisson"] == pytest.approx(
        (paper["K_s"] - paper["G_s"]) / (paper["K_s"] + paper["G_s"]), rel=1e-12)
    with pytest.raises(IndexError, match="body = 1"):
        Simulation(scene | {"G": 0.05}).moduli(1)


def test_help_and_stubs_are_installed():
    doc = Simulation.__doc__
    assert "scene" in doc and "ValueError" in doc and "UnstableError" in doc
    for name in ("step", "run_steps", "state", "from_state", "vertices", "triangles", "velocity", "phi",
                 "slice_y", "trace_open", "trace_close", "set_wall_velocity", "set_pressure_drop"):
        assert getattr(Simulation, name).__doc__, name
    assert "float64" in Simulation.velocity.__doc__ and "int64" in Simulation.triangles.__doc__
    package = Path(capsule_lbm.__file__).parent
    assert (package / "__init__.pyi").exists() and (package / "py.typed").exists()
    stubs = (package / "__init__.pyi").read_text()
    assert "def D_xz(self) -> float:" in stubs and "Taylor" in stubs  # generated from the outputs table
    assert issubclass(UnstableError, RuntimeError)
    assert "Simulation" in repr(Simulation(SMALL))


def test_outputs_come_from_the_one_table():
    sim = Simulation(SMALL)
    sim.step(0.05)
    assert capsule_lbm.OUTPUTS == Simulation.output_names()
    assert capsule_lbm.OUTPUTS[:3] == ["time", "steps", "D_xz"] and "volume_added" in capsule_lbm.OUTPUTS
    assert isinstance(sim.steps, int) and sim.steps == 80 and isinstance(sim.D_xz, float)
    assert len(sim.centroid) == 3 and len(sim.marker) == 3 and sim.phi_total is None
    assert {"D_xz", "centroid", "marker", "volume_added"} <= set(dir(sim))
    with pytest.raises(AttributeError, match="no attribute 'centroid_q'"):
        sim.centroid_q
    assert "radius" in capsule_lbm.SCENE_KEYS and "precision" in capsule_lbm.SCENE_KEYS


def test_a_panic_poisons_the_simulation():
    sim = Simulation(SMALL)
    with pytest.raises(RuntimeError, match="panic"):
        sim._panic_for_test()
    for call in (lambda: sim.step(0.05), lambda: sim.D_xz, lambda: sim.state()):
        with pytest.raises(RuntimeError, match="unusable"):
            call()
    other = Simulation(SMALL)  # other simulations are unaffected
    other.step(0.05)
    assert other.D_xz > 0.0


def test_numpy_values_in_a_scene_dict():
    plain = Simulation(SMALL)
    scene = {**SMALL, "radius": np.int64(4), "G": np.float32(0.1), "nu": np.float64(0.1),
             "domain": np.array([24, 16, 24]), "mesh_level": np.int32(2)}
    sim = Simulation(scene)
    assert sim.scene["config"]["domain"] == [24, 16, 24] and sim.scene["config"]["radius"] == 4.0
    assert sim.scene["config"]["G"] == float(np.float32(0.1))
    plain.step(0.05)
    with_np = Simulation({**scene, "G": 0.1})
    with_np.step(0.05)
    assert with_np.D_xz == plain.D_xz
    with pytest.raises(ValueError, match="nu"):
        Simulation({**SMALL, "nu": np.float32("nan")})


def test_ctrl_c_interrupts_a_long_step():
    """SIGINT during a step that would run for minutes raises KeyboardInterrupt within a few
    seconds, and the simulation stays consistent: its time matches the steps done and it steps on."""
    import signal
    import subprocess
    import sys

    # The child restores Python's Ctrl-C handler: a shell that starts the test run in the
    # background passes SIGINT on ignored, and Python then installs none.
    child = r"""
import signal, sys, time
signal.signal(signal.SIGINT, signal.default_int_handler)
from capsule_lbm import Simulation
sim = Simulation({"scene": "shear", "shape": "none", "domain": [8, 4, 16], "wall_velocity": 0.01,
                  "nu": 0.1, "threads": 1})
print("ready", flush=True)
t0 = time.monotonic()
try:
    sim.step(1e5)  # 8e7 lattice steps
except KeyboardInterrupt:
    print("interrupted", time.monotonic() - t0, sim.steps, sim.time == sim.steps / 800.0, flush=True)
    before = sim.steps
    sim.step(0.01)
    print("went on", sim.steps - before, flush=True)
"""
    p = subprocess.Popen([sys.executable, "-c", child], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "ready"
    time.sleep(0.5)
    p.send_signal(signal.SIGINT)
    try:
        out, err = p.communicate(timeout=10)
    except subprocess.TimeoutExpired:
        p.kill()
        pytest.fail("the step ignored SIGINT for 10 s")
    assert p.returncode == 0, err
    lines = out.splitlines()
    word, seconds, steps, consistent = lines[0].split()
    assert word == "interrupted" and float(seconds) < 5.0 and int(steps) > 0 and consistent == "True", out
    # The next step runs to floor((t + 0.01) · 800): 8 or 9 steps from a time on a step.
    assert lines[1] == "went on 8", out


def test_several_bodies_are_listed_per_body():
    """Two identical capsules placed point-symmetrically about the centre of a shear box
    deform alike (the flow is symmetric under that reflection): equal D_xz and inclination,
    centroids mirrored; body 0's outputs are the plain attributes; meshes per body."""
    scene = {
        "scene": "shear", "domain": [32, 16, 24], "G": 0.1, "Re": 0.1, "nu": 0.1, "radius": 4,
        "mesh_level": 2, "threads": 1,
        "bodies": [{"center": [9, 8, 10]}, {"center": [23, 8, 14]}],
    }
    sim = Simulation(scene)
    sim.run_steps(200)
    assert sim.body_count == 2
    a, b = sim.bodies()
    assert a["D_xz"] == sim.D_xz and a["centroid"] == sim.centroid and a["volume"] == sim.volume
    assert a["D_xz"] > 1e-3
    assert abs(a["D_xz"] - b["D_xz"]) <= 1e-9 * a["D_xz"], (a, b)
    assert abs(a["inclination"] - b["inclination"]) <= 1e-9, (a, b)
    for k in range(3):
        assert abs(a["centroid"][k] + b["centroid"][k] - 1.0) <= 1e-9, (a, b)
    assert sim.vertices(1).shape == sim.vertices(0).shape and sim.triangles(1).shape[1] == 3
    assert not np.array_equal(sim.vertices(0), sim.vertices(1))
    with pytest.raises(IndexError, match="body = 2 is out of range"):
        sim.vertices(2)


def test_counters_keys_and_stage_times_are_consistent():
    """counters() has the documented keys; its step count follows the steps run; every time is
    non-negative and grows; each part fits inside its stage (interpolation in "moving";
    contact, membrane and spreading in "forces"); the four stages fit inside the wall time of
    the calls; with two bodies in contact range the contact stage takes time."""
    scene = dict(SMALL, domain=[32, 16, 24], threads=1, bodies=[{"center": [11, 8, 12]}, {"center": [20, 8, 12]}])
    sim = Simulation(scene)
    stages = ["moving", "fluid", "forces", "measuring"]
    parts = ["interpolation", "contact", "membrane", "spreading"]
    c0 = sim.counters()
    assert set(c0) == set(stages + parts + ["steps"]), c0
    assert c0["steps"] == 0 and all(c0[k] == 0.0 for k in stages + parts), c0
    start = time.perf_counter()
    sim.run_steps(30)
    c1 = sim.counters()
    sim.run_steps(20)
    c2 = sim.counters()
    wall = time.perf_counter() - start
    assert (c1["steps"], c2["steps"]) == (30, 50) and sim.steps == 50
    assert isinstance(c2["steps"], int)
    for c in (c1, c2):
        assert all(isinstance(c[k], float) and c[k] >= 0.0 for k in stages + parts), c
        assert c["interpolation"] <= c["moving"], c
        assert c["contact"] + c["membrane"] + c["spreading"] <= c["forces"], c
    assert all(c2[k] >= c1[k] for k in stages + parts), (c1, c2)
    assert 0.0 < sum(c2[k] for k in stages) <= wall, (c2, wall)
    assert c2["fluid"] > 0.0 and c2["membrane"] > 0.0 and c2["contact"] > 0.0, c2
