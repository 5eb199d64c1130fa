"""FMI 2.0 Co-Simulation FMU: validation, physics through the FMU interface, state,
errors, repeated loading, and a C host on the official headers.

The FMU is built by `cargo fmu` (the fixture runs it; it is a no-op when up to date). Every
scene is tiny (R = 4, mesh level 2, 24x16x24 lattice, nu = 0.1) so the file runs in about a
minute on two cores.
"""

import ctypes
import json
import math
import os
import re
import shutil
import subprocess
import time
import zipfile
from pathlib import Path

import numpy as np
import pytest

import fmpy
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2FMUstate,
    fmi2LastSuccessfulTime,
    fmi2Terminated,
)
from fmpy.validation import validate_fmu

ROOT = Path(__file__).resolve().parents[2]

# The tiny shear scene: Gamma = Re nu / R^2 = 6.25e-4, 1600 lattice steps per t*,
# K1 = nu Gamma R / G = 2.5e-3 (below the ~3e-3 this explicit coupling tolerates).
TINY = dict(radius=4.0, mesh_level=2, Lx=24, Ly=16, Lz=24, nu=0.1, Re=0.1, G=0.1)

OUTPUTS = ["D_xz", "inclination", "centroid_x", "centroid_y", "centroid_z", "area", "volume", "max_velocity", "volume_added"]

# The per-body outputs (src/interface BODY_OUTPUTS) and the FMU's body slots (FMU_BODY_SLOTS):
# body 0 is the plain name, bodies 1..7 the indexed scalars after the Integer `body_count`.
BODY_OUTPUTS = ["D_xz", "inclination", "centroid_x", "centroid_y", "centroid_z", "area", "volume", "volume_added"]
BODY_SLOTS = 8
INDEXED = [f"{name}_{k}" for name in BODY_OUTPUTS for k in range(1, BODY_SLOTS)]

FMI2_CS_FUNCTIONS = """GetTypesPlatform GetVersion SetDebugLogging Instantiate FreeInstance SetupExperiment
EnterInitializationMode ExitInitializationMode Terminate Reset GetReal GetInteger GetBoolean GetString
SetReal SetInteger SetBoolean SetString GetFMUstate SetFMUstate FreeFMUstate SerializedFMUstateSize
SerializeFMUstate DeSerializeFMUstate GetDirectionalDerivative SetRealInputDerivatives
GetRealOutputDerivatives DoStep CancelStep GetStatus GetRealStatus GetIntegerStatus GetBooleanStatus
GetStringStatus""".split()


@pytest.fixture(scope="module")
def fmu_path():
    out = subprocess.run(["cargo", "fmu"], cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 0, f"cargo fmu failed:\n{out.stderr}"
    path = Path(out.stdout.strip().splitlines()[-1])
    assert path == ROOT / "target" / "fmu" / "capsule_lbm.fmu" or path.name == "capsule_lbm.fmu", path
    assert path.is_file()
    return path


@pytest.fixture(scope="module")
def unzipdir(fmu_path, tmp_path_factory):
    return extract(str(fmu_path), unzipdir=str(tmp_path_factory.mktemp("fmu")))


@pytest.fixture(scope="module")
def md(unzipdir):
    return read_model_description(unzipdir)


class Instance:
    """One FMU instance through fmpy's FMU2Slave, with the log messages collected."""

    live = []  # instances not yet closed; a failed test's are freed by `free_leftovers`

    def __init__(self, unzipdir, md, name="capsule", logging=False, guid=None):
        self.vars = {v.name: v for v in md.modelVariables}
        self.messages = []

        def log(env, instance, status, category, message):
            self.messages.append((status, category.decode(), message.decode()))

        self._log = fmi2CallbackLoggerTYPE(log)  # kept alive as long as the instance
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = self._log
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(fmpy.calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(fmpy.free)
        # fmpy's C proxy formats the variadic message before calling `log`.
        from fmpy.logging import addLoggerProxy

        addLoggerProxy(ctypes.byref(self.callbacks))
        self.slave = FMU2Slave(
            guid=guid or md.guid,
            unzipDirectory=unzipdir,
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        try:
            self.slave.instantiate(callbacks=self.callbacks, loggingOn=logging)
        except Exception:
            self.slave.freeLibrary()
            raise
        self.time = 0.0
        Instance.live.append(self)

    def set(self, **values):
        for name, x in values.items():
            v = self.vars[name]
            if v.type == "Real":
                self.slave.setReal([v.valueReference], [float(x)])
            elif v.type == "Integer":
                self.slave.setInteger([v.valueReference], [int(x)])
            else:
                self.slave.setString([v.valueReference], [str(x)])

    def init(self, **values):
        self.slave.setupExperiment(startTime=0.0)
        self.slave.enterInitializationMode()
        self.set(**values)
        self.slave.exitInitializationMode()

    def get(self, *names):
        return self.slave.getReal([self.vars[n].valueReference for n in names])

    def step(self, h):
        self.slave.doStep(currentCommunicationPoint=self.time, communicationStepSize=h)
        self.time += h

    def errors(self):
        return [m for s, _, m in self.messages if s >= 3]

    def close(self, terminate=True):
        if self not in Instance.live:
            return
        Instance.live.remove(self)
        try:
            if terminate:
                self.slave.terminate()
        finally:
            self.slave.freeInstance()
            self.slave.freeLibrary()


@pytest.fixture(autouse=True)
def free_leftovers():
    """Frees the instances a failed test left open, so later tests see the library unloaded."""
    yield
    for inst in list(Instance.live):
        try:
            inst.close(terminate=False)
        except Exception:
            pass


def trajectory(inst, n, h):
    rows = []
    for _ in range(n):
        inst.step(h)
        rows.append(inst.get(*OUTPUTS))
    return np.array(rows)


# ---- the archive and its description -------------------------------------------------------


def test_fmpy_validate_passes(fmu_path, md, unzipdir):
    assert validate_fmu(str(fmu_path)) == []
    names = {v.name: v for v in md.modelVariables}
    params = "scene shape radius G Re viscosity_ratio C_a C_A C_V mesh_level Lx Ly Lz offset_z nu trace_path threads membrane_law Ca skalak_C mesh bending ib_kernel bodies_json interior_marker".split()
    assert [n for n in names if names[n].causality == "parameter"] == params
    assert [n for n in names if names[n].causality == "input"] == ["wall_velocity", "pressure_drop"]
    assert [n for n in names if names[n].causality == "output"] == OUTPUTS + ["body_count"] + INDEXED
    assert names["wall_velocity"].start == "1" and names["pressure_drop"].start == "1"
    for n in ["scene", "shape", "trace_path", "membrane_law", "mesh", "ib_kernel", "interior_marker"]:
        assert names[n].type == "String"
    for n in ["mesh_level", "Lx", "Ly", "Lz", "threads"]:
        assert names[n].type == "Integer"
    cs = md.coSimulation
    assert cs.canHandleVariableCommunicationStepSize and cs.canGetAndSetFMUstate and cs.canSerializeFMUstate
    assert md.defaultExperiment.stopTime == "2" and md.defaultExperiment.stepSize == "0.1"
    assert re.fullmatch(r"\{[0-9a-f]{8}(-[0-9a-f]{4}){3}-[0-9a-f]{12}\}", md.guid)
    # No output depends directly on an input (see fmu/src/xml.rs).
    assert all(u.dependencies == [] for u in md.outputs)
    with zipfile.ZipFile(fmu_path) as z:
        files = set(z.namelist())
    assert {"modelDescription.xml", "binaries/linux64/capsule_lbm.so", "documentation/index.html"} <= files
    # All 34 functions, by the standard's names.
    lib = ctypes.CDLL(os.path.join(unzipdir, "binaries", "linux64", "capsule_lbm.so"))
    missing = [f for f in FMI2_CS_FUNCTIONS if not hasattr(lib, "fmi2" + f)]
    assert len(FMI2_CS_FUNCTIONS) == 34 and missing == []


def test_per_body_outputs_have_stable_references(md):
    """body_count follows the last parameter (bodies_json, 34); the indexed scalars follow it name by
    name (D_xz_1 .. D_xz_7, inclination_1 ..), so appending a per-body output moves none."""
    names = {v.name: v for v in md.modelVariables}
    added = [names[n].valueReference for n in ("mesh", "bending", "ib_kernel", "bodies_json")]
    assert added == [31, 32, 33, 34]
    assert (names["body_count"].valueReference, names["body_count"].type) == (35, "Integer")
    assert names["body_count"].variability == "discrete"
    for n, name in enumerate(INDEXED):
        v = names[name]
        assert (v.valueReference, v.type, v.causality) == (36 + n, "Real", "output"), name
        assert v.unit == names[name.rsplit("_", 1)[0]].unit, name
    assert f"D_xz_{BODY_SLOTS}" not in names


def test_body_slots_read_the_bodies_and_zero_past_them(unzipdir, md):
    """One body: body_count = 1, and every indexed slot 1..7 reads 0 while body 0's plain
    outputs move; without a body (periodic scene, shape none) body_count = 0."""
    i = Instance(unzipdir, md)
    i.init(**TINY)
    i.step(0.05)
    count = i.slave.getInteger([i.vars["body_count"].valueReference])
    body0 = i.get(*BODY_OUTPUTS)
    slots = i.get(*INDEXED)
    i.close()
    assert count == [1]
    assert body0[0] > 1e-4 and body0[5] > 0.9, body0  # D_xz grew; area near 1
    assert slots == [0.0] * len(INDEXED)

    empty = Instance(unzipdir, md)
    empty.init(scene="periodic", shape="none", Lx=24, Ly=16, Lz=24, nu=0.1, Re=0, G=0)
    empty.step(0.01)
    assert empty.slave.getInteger([empty.vars["body_count"].valueReference]) == [0]
    assert empty.get("D_xz_1", "centroid_z_7") == [0.0, 0.0]
    empty.close()


def test_bodies_json_gives_several_bodies_whose_slots_match_the_module(unzipdir, md):
    """The parameter bodies_json carries the scene key bodies: two capsules, body_count = 2,
    slot 1 equal bit for bit to body 1 of the same scene run through the Python module, slots
    past it 0; a list that is not JSON is refused naming the parameter."""
    import capsule_lbm

    bodies = [{"center": [9, 8, 10]}, {"center": [23, 8, 14], "radius": 3}]
    scene = dict(TINY, Lx=32)
    i = Instance(unzipdir, md)
    i.init(bodies_json=json.dumps(bodies), **scene)
    i.step(0.05)
    count = i.slave.getInteger([i.vars["body_count"].valueReference])
    slot1 = i.get(*[f"{name}_1" for name in BODY_OUTPUTS])
    slot2 = i.get(*[f"{name}_2" for name in BODY_OUTPUTS])
    body0 = i.get(*BODY_OUTPUTS)
    i.close()
    sim = capsule_lbm.Simulation({
        "scene": "shear", "radius": 4.0, "mesh_level": 2, "domain": [32, 16, 24], "nu": 0.1,
        "Re": 0.1, "G": 0.1, "bodies": bodies,
    })
    sim.step(0.05)
    flat = lambda b: [b["D_xz"], b["inclination"], *b["centroid"], b["area"], b["volume"], b["volume_added"]]
    ours = [flat(b) for b in sim.bodies()]
    assert count == [2]
    assert [body0, slot1] == ours
    assert slot2 == [0.0] * len(BODY_OUTPUTS)
    assert slot1[0] > 1e-4 and slot1 != body0

    bad = Instance(unzipdir, md)
    bad.slave.setupExperiment(startTime=0.0)
    bad.slave.enterInitializationMode()
    bad.set(bodies_json="[{center: 1}]", **scene)
    with pytest.raises(FMICallException):
        bad.slave.exitInitializationMode()
    assert any("parameter `bodies_json`" in m for m in bad.errors()), bad.errors()
    bad.close(terminate=False)


# ---- physics through the FMU ------------------------------------------------------------------


def taylor_dxz(G, poisson=0.76, shear_modulus_over_k1=0.4577):
    """Barthes-Biesel & Rallison small-deformation D_xz for the scene's G (docs/membrane.md:
    Ca = G K1/G_s with G_s = 0.4577 K1 for the octahedral sphere mesh, nu_s = 0.76)."""
    ca = G / shear_modulus_over_k1
    return 1.25 * (2 + poisson) / (1 + poisson) * ca


def test_driven_restoration(fmu_path):
    """wall_velocity = 1 for t* < 1, then 0: D_xz rises, then relaxes toward 0 (paper Fig. 13)."""
    signal = np.array(
        [(0.0, 1.0, 0.0), (1.0, 1.0, 0.0), (1.0, 0.0, 0.0), (2.0, 0.0, 0.0)],
        dtype=[("time", float), ("wall_velocity", float), ("pressure_drop", float)],
    )
    r = simulate_fmu(str(fmu_path), start_values=TINY, input=signal, stop_time=2.0, output_interval=0.05, output=["D_xz", "volume"])
    t, d = r["time"], r["D_xz"]
    assert abs(d[0]) < 1e-9, "a sphere starts undeformed"
    k = int(np.argmax(d))
    peak = d[k]
    # The drive stops at t* = 1: the peak is there, a good fraction of the steady Taylor value
    # (the capsule is still deforming at t* = 1), and not above it.
    assert 0.95 <= t[k] <= 1.1, t[k]
    assert 0.3 * taylor_dxz(0.1) < peak < 1.2 * taylor_dxz(0.1), (peak, taylor_dxz(0.1))
    assert np.all(np.diff(d[: k + 1]) > 0), "D_xz rises while driven"
    after = d[k:]
    assert np.all(np.diff(after) < 1e-4), f"relaxation is not monotone: {after}"
    assert after[-1] < 0.5 * peak, (after[-1], peak)


def duct_profile(terms=60):
    """Square duct of side H under gradient G/mu = 1, H = 1: centreline speed and mean speed
    from the series solution (e.g. White, Viscous Fluid Flow, Eq. 3-48)."""
    a = 0.5
    centre = 0.0
    mean = 0.0
    for n in range(1, 2 * terms, 2):
        centre += (-1) ** ((n - 1) // 2) * (1 - 1 / math.cosh(n * math.pi / 2)) / n**3
        mean += math.tanh(n * math.pi / 2) / n**5
    centre *= 16 * a * a / math.pi**3
    mean = a * a / 3 * (1 - (192 / math.pi**5) * mean)
    return centre, mean


def test_pipe_pressure_drop_moves_the_capsule_downstream(fmu_path):
    """A pipe scene driven by the pressure_drop input: the centred capsule is carried downstream
    at the speed Faxen's law gives from the duct's analytic profile, U = u(0) + R^2/6 lap(u)."""
    pipe = dict(TINY, scene="pipe", Lz=16, Re=1.0, G=0.3, C_a=1.0)
    # Control: pressure_drop = 0 -> no flow, the capsule stays.
    still = simulate_fmu(str(fmu_path), start_values=dict(pipe, pressure_drop=0.0), stop_time=0.2, output_interval=0.1, output=["centroid_x", "max_velocity"])
    assert np.all(still["max_velocity"] < 1e-12) and np.allclose(still["centroid_x"], 0.5, rtol=0, atol=1e-12)

    # The start value 1 is the nominal drive.
    r = simulate_fmu(str(fmu_path), start_values=pipe, stop_time=1.5, output_interval=0.25,
                     output=["centroid_x", "centroid_y", "centroid_z"])
    t, cx = r["time"], r["centroid_x"]
    # Expected, from the scene's definitions only: t* = t u_mean / D with D = 2R, so over
    # dt* the capsule moves (U/u_mean) dt* D, a fraction (U/u_mean) dt* D / Lx of the domain.
    H, R, Lx = 16.0, 4.0, 24.0
    centre, mean = duct_profile()  # per unit G/mu, H = 1
    u_ratio = centre / mean - (R / H) ** 2 / 6 / mean  # lap(u) = -G/mu
    assert 1.7 < u_ratio < 1.9, u_ratio
    i0, i1 = list(t).index(0.5), list(t).index(1.5)  # after the start-up (viscous time H^2/(2 pi^2 nu) ~ 0.1 t*)
    expected = u_ratio * (t[i1] - t[i0]) * 2 * R / Lx
    moved = cx[i1] - cx[i0]
    assert abs(moved / expected - 1) < 0.15, (moved, expected)
    assert np.all(np.diff(cx) > 0), "always downstream"
    assert np.allclose(r["centroid_y"], 0.5, atol=1e-6) and np.allclose(r["centroid_z"], 0.5, atol=1e-6), "stays centred"


# ---- instances and state ------------------------------------------------------------------------


def test_two_instances_side_by_side_match_separate_runs(unzipdir, md):
    n, h = 4, 0.05

    def alone(G):
        i = Instance(unzipdir, md, name=f"G{G}")
        i.init(**dict(TINY, G=G))
        rows = trajectory(i, n, h)
        i.close()
        return rows

    a_alone, b_alone = alone(0.1), alone(0.2)
    a, b = Instance(unzipdir, md, name="a"), Instance(unzipdir, md, name="b")
    a.init(**dict(TINY, G=0.1))
    b.init(**dict(TINY, G=0.2))
    a_rows, b_rows = [], []
    for _ in range(n):
        a.step(h)
        b.step(h)
        a_rows.append(a.get(*OUTPUTS))
        b_rows.append(b.get(*OUTPUTS))
    a.close()
    b.close()
    assert np.array_equal(np.array(a_rows), a_alone)
    assert np.array_equal(np.array(b_rows), b_alone)
    # The two runs differ, so the comparison could tell them apart.
    assert not np.array_equal(a_alone, b_alone)


def test_state_round_trip_is_bit_exact(unzipdir, md):
    i = Instance(unzipdir, md)
    i.init(**TINY)
    i.step(0.1)
    state = i.slave.getFMUstate()
    t0 = i.time
    first = trajectory(i, 4, 0.05)
    # Roll back and replay, with another step size: whole lattice steps, remainder carried.
    i.slave.setFMUstate(state)
    i.time = t0
    replay = trajectory(i, 2, 0.1)
    assert np.array_equal(replay, first[1::2])
    # Serialize, and continue in a fresh instance that had other (default) parameters.
    blob = i.slave.serializeFMUstate(state)
    i.slave.freeFMUstate(state)
    j = Instance(unzipdir, md, name="fresh")
    j.init()
    assert abs(j.get("D_xz")[0]) < 1e-9
    j.slave.setFMUstate(j.slave.deSerializeFMUstate(blob))
    assert j.slave.getReal([j.vars["G"].valueReference]) == [0.1] and j.slave.getReal([j.vars["radius"].valueReference]) == [4.0]
    j.time = t0
    again = trajectory(j, 4, 0.05)
    assert np.array_equal(again, first)
    assert first[-1][0] > first[0][0] > 0
    with pytest.raises(FMICallException):
        j.slave.deSerializeFMUstate(b"not a state" + blob[11:])
    assert any("not a state of this FMU" in m for m in j.errors())
    i.close()
    j.close()


# ---- errors ------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "values, named",
    [
        (dict(nu=5.0), "`nu` = 5 is out of range: allowed (0, 0.4]"),
        (dict(radius=-1.0), "`radius` = -1"),
        (dict(mesh_level=9), "`mesh_level` = 9"),
        (dict(Lz=0), "`Lx`, `Ly`, `Lz` = 24, 16, 0"),
        (dict(Lx=2), "`Lx` (domain[0]) = 2"),
        (dict(scene="couette"), "`scene` = \"couette\""),
        (dict(shape="cube"), "`shape` = \"cube\""),
        (dict(viscosity_ratio=100.0), "`viscosity_ratio` = 100"),
    ],
)
def test_invalid_parameters_fail_at_exit_initialization(unzipdir, md, values, named):
    i = Instance(unzipdir, md)
    i.slave.setupExperiment(startTime=0.0)
    i.slave.enterInitializationMode()
    i.set(**dict(TINY, **values))
    with pytest.raises(FMICallException) as e:
        i.slave.exitInitializationMode()
    assert e.value.status == 3  # fmi2Error
    assert any(named in m and "fmi2ExitInitializationMode" in m for m in i.errors()), i.errors()
    i.close(terminate=False)


def test_invalid_input_and_blow_up_are_errors(unzipdir, md):
    i = Instance(unzipdir, md)
    i.init(**TINY)
    with pytest.raises(FMICallException):
        i.set(wall_velocity=1e6)
    assert any("`wall_velocity` = 1000000" in m for m in i.errors()), i.errors()
    assert i.get("wall_velocity") == [1.0]
    i.close()
    # A membrane too stiff for the explicit coupling (K1 = 0.25, limit 0.074) is refused at
    # initialization naming K1; forced past the pre-flight (CAPSULE_NO_PREFLIGHT, the hook the
    # stability probes use) it blows up in fmi2DoStep: the step says why, fmi2Terminated turns
    # true, and every later step is refused.
    r = Instance(unzipdir, md)
    with pytest.raises(FMICallException):
        r.init(**dict(TINY, G=0.001))
    assert any("K1" in m and "too stiff" in m for m in r.errors()), r.errors()
    r.close(terminate=False)
    b = Instance(unzipdir, md)
    os.environ["CAPSULE_NO_PREFLIGHT"] = "1"
    try:
        b.init(**dict(TINY, G=0.0002))  # K1 = 1.25, 17 times the limit
    finally:
        del os.environ["CAPSULE_NO_PREFLIGHT"]
    with pytest.raises(FMICallException) as e:
        for _ in range(20):
            b.step(0.05)
    assert e.value.status == 3
    assert any("blew up" in m and "step" in m for m in b.errors()), b.errors()
    assert b.slave.getBooleanStatus(fmi2Terminated)
    assert math.isfinite(b.slave.getRealStatus(fmi2LastSuccessfulTime))
    assert all(math.isfinite(x) for x in b.get(*OUTPUTS)), "last good outputs, never NaN"
    with pytest.raises(FMICallException):
        b.slave.doStep(currentCommunicationPoint=b.time, communicationStepSize=0.05)
    b.close()


def test_threads_one_and_two_give_the_same_bits(unzipdir, md):
    """Each instance runs its own pool of `threads` workers; the results do not depend on it."""
    runs = []
    for n in (1, 2):
        i = Instance(unzipdir, md, name=f"threads{n}")
        i.init(**TINY, threads=n)
        runs.append(trajectory(i, 3, 0.05))
        i.close()
    assert np.array_equal(runs[0], runs[1])
    assert runs[0][-1][0] > 0


def test_a_step_past_the_call_bound_is_discarded_with_its_reason(unzipdir, md):
    """h = 1e7 implies 1.6e10 lattice steps, over the 1e9 one call may run: fmi2Discard at once
    (logged even with logging off), the slave stays at its time and steps on."""
    i = Instance(unzipdir, md)
    i.init(**TINY)
    t0 = time.monotonic()
    with pytest.raises(FMICallException) as e:
        i.slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e7)
    assert time.monotonic() - t0 < 5.0
    assert e.value.status == 2
    assert any("refused" in m and "at most 1e9 per call" in m for _, _, m in i.messages), i.messages
    assert i.slave.getRealStatus(fmi2LastSuccessfulTime) == 0.0
    i.step(0.05)
    assert i.get("D_xz")[0] > 0
    i.close()


def test_foreign_and_stale_state_pointers_are_refused(unzipdir, md):
    """fmi2FMUstate handles carry a tag and their instance: garbage, another instance's handle
    and a freed handle are refused with a logged reason instead of being used."""
    i = Instance(unzipdir, md)
    i.init(**TINY)
    garbage = ctypes.create_string_buffer(b"\x55" * 256)
    foreign = fmi2FMUstate(ctypes.addressof(garbage))
    size = ctypes.c_size_t()
    for call in (
        lambda: i.slave.setFMUstate(foreign),
        lambda: i.slave.fmi2SerializedFMUstateSize(i.slave.component, foreign, ctypes.byref(size)),
        lambda: i.slave.serializeFMUstate(foreign),
        lambda: i.slave.freeFMUstate(foreign),
    ):
        with pytest.raises(FMICallException):
            call()
    assert sum("not a live FMU state" in m and "0x5555555555555555" in m for m in i.errors()) == 4, i.errors()
    state = i.slave.getFMUstate()
    stale = fmi2FMUstate(state.value)
    i.slave.freeFMUstate(state)
    with pytest.raises(FMICallException):
        i.slave.setFMUstate(stale)
    assert any("not a live FMU state" in m for m in i.errors()[4:]), i.errors()
    # (fmpy's logger proxy goes to the latest instance's log from here on.)
    state = i.slave.getFMUstate()
    j = Instance(unzipdir, md, name="other")
    j.init(**TINY)
    with pytest.raises(FMICallException):
        j.slave.setFMUstate(state)
    assert any("belongs to another instance" in m for m in j.errors()), j.errors()
    i.slave.freeFMUstate(state)
    i.step(0.05)  # the instance is unharmed
    i.close()
    j.close()


def test_wrong_guid_is_refused(unzipdir, md):
    with pytest.raises(Exception, match="Failed to instantiate"):
        Instance(unzipdir, md, guid="{00000000-0000-0000-0000-000000000000}")


def test_trace_recorded_through_the_fmu_reads_and_replays(unzipdir, md, tmp_path):
    """trace_path: the trace opens at the end of initialization and closes at fmi2Terminate.
    The official mcap reader reads it with CRC validation, every message validates against the
    schema stored in the file, and the CLI replays it bit for bit, input change included."""
    import json, subprocess
    import jsonschema
    from mcap.reader import make_reader
    path = tmp_path / "fmu.mcap"
    i = Instance(unzipdir, md)
    i.init(**dict(TINY, trace_path=str(path)))
    for k in range(4):
        if k == 2:
            i.set(wall_velocity=0.5)
        i.step(0.05)
    i.close()
    with open(path, "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        summary = reader.get_summary()
        counts = {c.topic: summary.statistics.channel_message_counts[c.id] for c in summary.channels.values()}
        for schema, channel, message in reader.iter_messages():
            jsonschema.validate(json.loads(message.data), json.loads(schema.data))
    # /outputs at open (t = 0) and after each of the 4 steps.
    assert counts["/outputs"] == 5 and counts["/scene"] == 1, counts
    binary = ROOT / "target" / "release" / "capsule-lbm"
    r = subprocess.run([str(binary), "replay", str(path), "--threads", "1"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr


# ---- repeated loading ----------------------------------------------------------------------------


def threads():
    return len(os.listdir("/proc/self/task"))


def test_load_run_unload_50_times(unzipdir, md):
    """fmpy-style use: load the library, run, free, dlclose; 50 times. No worker thread may
    outlive its instance, dlclose must really unload the library (nothing of it is left
    running or registered). Leaks are checked by valgrind in `test_c_host_leaks_nothing`."""
    so = os.path.join(unzipdir, "binaries", "linux64", "capsule_lbm.so")
    base_threads = threads()
    for k in range(50):
        i = Instance(unzipdir, md, name=f"run{k}")
        i.init(**TINY)
        i.step(0.01)
        assert i.get("max_velocity")[0] > 0
        i.close()
        assert threads() == base_threads, f"run {k}: worker threads outlived the instance"
        assert so not in Path("/proc/self/maps").read_text(), f"run {k}: the library stayed loaded after dlclose"


# ---- a C host on the official headers ---------------------------------------------------------


@pytest.fixture(scope="module")
def fmu_host(tmp_path_factory):
    """tests/c/fmu_host.c built against fmpy's copy of the official FMI 2.0 headers."""
    gcc = shutil.which("gcc")
    assert gcc, "gcc is needed (tests/run_all.sh installs it)"
    headers = Path(fmpy.__file__).parent / "c-code"
    assert (headers / "fmi2Functions.h").is_file()
    exe = tmp_path_factory.mktemp("host") / "fmu_host"
    source = str(ROOT / "tests" / "c" / "fmu_host.c")
    build = subprocess.run(
        [gcc, "-std=c99", "-g", "-Wall", "-Wextra", "-Werror", "-I", str(headers), source, "-o", str(exe), "-ldl"],
        capture_output=True,
        text=True,
    )
    assert build.returncode == 0, build.stderr
    return exe


def host_args(unzipdir, md):
    so = Path(unzipdir) / "binaries" / "linux64" / "capsule_lbm.so"
    refs = [f"{v.name}={v.valueReference}" for v in md.modelVariables]
    return [str(so), md.guid, (Path(unzipdir) / "resources").as_uri(), *refs]


def test_c_host_drives_the_fmu(unzipdir, md, fmu_host):
    run = subprocess.run([str(fmu_host), *host_args(unzipdir, md)], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    assert "all checks passed" in run.stderr
    rows = [[float(x) for x in line.split()] for line in run.stdout.splitlines()]
    # The same run through fmpy gives the same numbers, to the last bit.
    i = Instance(unzipdir, md)
    i.init(**TINY)
    ours = []
    for _ in range(4):
        i.step(0.05)
        ours.append([i.time] + i.get("D_xz", "area", "volume"))
    i.close()
    assert len(rows) == 4
    assert np.array_equal(np.array(rows)[:, 1:], np.array(ours)[:, 1:])


def test_c_host_leaks_nothing(unzipdir, md, fmu_host):
    """Every path of the C host (instances, steps, states saved, restored, serialized and
    corrupted, failed initialization) under valgrind's memcheck: no invalid access, and
    nothing definitely or indirectly lost. The library stays loaded to the end
    (FMU_HOST_KEEP_LOADED), so that its process-wide statics count as reachable."""
    valgrind = shutil.which("valgrind")
    assert valgrind, "valgrind is needed (tests/run_all.sh installs it)"
    flags = ["--error-exitcode=1", "--leak-check=full", "--show-leak-kinds=definite,indirect"]
    flags.append("--errors-for-leak-kinds=definite,indirect")
    env = dict(os.environ, FMU_HOST_KEEP_LOADED="1")
    run = subprocess.run([valgrind, *flags, str(fmu_host), *host_args(unzipdir, md)], capture_output=True, text=True, timeout=600, env=env)
    assert run.returncode == 0, run.stderr[-4000:]
    assert "all checks passed" in run.stderr
    assert "definitely lost: 0 bytes" in run.stderr or "All heap blocks were freed" in run.stderr, run.stderr[-2000:]
