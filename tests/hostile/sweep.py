"""The hostile-input sweep: several hundred bad inputs through the C ABI (ctypes on
target/release/libcapsule_lbm.so), the FMU (fmpy on target/fmu/capsule_lbm.fmu) and the CLI
(target/release/capsule-lbm), each classified as

  clear     an error whose message names the key or parameter and fits in 256 bytes (both
            after the name of the function that reports it)
  accepted  the input was taken (a valid edge value)
  unclear   an error whose message does not name it, or is longer than 256 bytes
  panic     a message that contains "panicked"
  crash     the process died on a signal
  hang      no answer within the case's time limit

One worker process per front end loops over its cases and reports each as a JSON line; when a
worker dies or stops answering, the case it was on is classified and a new worker resumes
after it. `python tests/hostile/sweep.py [--write docs/data/hostile_sweep.json]` prints the
counts; tests/python/test_hostile.py runs it and asserts 0 crashes, hangs, panics and unclear.
"""

import ctypes
import json
import os
import queue
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
LIB = ROOT / "target" / "release" / "libcapsule_lbm.so"
FMU = ROOT / "target" / "fmu" / "capsule_lbm.fmu"
BIN = ROOT / "target" / "release" / "capsule-lbm"
CASE_LIMIT_S = 20
MAX_MESSAGE = 256

TINY = {"scene": "shear", "radius": 3, "domain": [16, 12, 16], "G": 0.1, "Re": 0.1, "nu": 0.1,
        "mesh_level": 1, "threads": 1}
NUMBER_KEYS = ["Re", "nu", "viscosity_ratio", "wall_velocity", "pressure_drop", "radius", "G", "K1",
               "C_a", "C_A", "C_V", "offset_z", "mesh_level", "equilibration_steps", "threads",
               "memory_limit_mib"]
# Raw JSON text of each hostile value (NaN and 1e999 are not JSON numbers: refused by the parser).
BAD_NUMBERS = ["1e300", "-1e300", "1e-300", "-1", "0", "NaN", "1e999", '"4"', "true", "null", "[1]", "{}"]


def scene_text(key, raw):
    body = json.dumps({k: v for k, v in TINY.items() if k != key})
    return body[:-1] + f', "{key}": {raw}}}'


def scene_cases():
    """(id, scene JSON text, names a clear message may carry)."""
    cases = [(f"{k}={v}", scene_text(k, v), [k]) for k in NUMBER_KEYS for v in BAD_NUMBERS]
    for d in ["[1024,1024,1024]", "[700,700,700]", "[4097,16,16]", "[0,16,16]", "[16,16]", "[16,16,16,16]",
              "[1e300,16,16]", "[-16,16,16]", '"big"', "[16.5,16,16]"]:
        cases.append((f"domain={d}", scene_text("domain", d), ["domain"]))
    for v in ["[1e300,0,0]", "[0.5,0,0,0]", '"fast"', "[NaN,0,0]"]:
        cases.append((f"initial_velocity={v}", scene_text("initial_velocity", v), ["initial_velocity"]))
    for k in ["scene", "shape", "phase_field", "disk_axis", "precision", "coupling_velocity", "volume_correction"]:
        for v in ['"nonsense"', "7", "null", "[]"]:
            cases.append((f"{k}={v}", scene_text(k, v), [k]))
    for k in ["radious", "Domain", "xyz", "G "]:
        cases.append((f"unknown {k!r}", scene_text(k, "1"), [k.strip()]))
    cases.append(("radius=400", json.dumps({"radius": 400}), ["radius", "memory"]))
    malformed = ["", " ", "[]", "{", "}", "{\"radius\":}", "{\"radius\" 4}", "null", "42", "\"scene\"",
                 "{\"radius\":4,}", "{\"radius\":4}{}", "\u0000", "{'radius':4}"]
    cases += [(f"malformed {m!r}", m, ["scene", "JSON", "json"]) for m in malformed]
    return cases


def verdict(case_id, ok, message, names):
    """The class of one case; the length limit applies to the message after the name of the
    function that reports it (`fmi2DoStep: `, `capsule_init: `), which the logger adds."""
    if ok:
        return {"id": case_id, "class": "accepted"}
    message = message or ""
    head, sep, rest = message.partition(": ")
    body = rest if sep and (head.startswith("fmi2") or head.startswith("capsule_")) else message
    if "panicked" in message:
        c = "panic"
    elif len(body.encode()) <= MAX_MESSAGE and any(n in body for n in names):
        c = "clear"
    else:
        c = "unclear"
    return {"id": case_id, "class": c, "message": message}


# ------------------------------------------------------------------------------ C ABI worker

def capi_cases():
    cases = [("capi", "init " + i, {"scene": s, "names": n}) for i, s, n in scene_cases()]
    for dt in ["1e300", "nan", "inf", "-inf", "-1", "-1e-300", "0", "1e-300"]:
        cases.append(("capi", f"do_step {dt}", {"step": float(dt), "names": ["dt"]}))
    for n in [2 ** 64 - 1, 2 ** 40, 10 ** 9 + 1]:
        cases.append(("capi", f"run_steps {n}", {"run_steps": n, "names": ["n"]}))
    for fn in ["set_wall_velocity", "set_pressure_drop"]:
        for v in ["1e300", "nan", "inf", "-1e300", "-1"]:
            cases.append(("capi", f"{fn} {v}", {"input": fn, "value": float(v), "names": [fn[4:]]}))
    for kind in ["empty", "garbage", "truncated", "flipped", "other scene", "huge length"]:
        cases.append(("capi", f"state_load {kind}", {"state": kind, "names": ["state", "snapshot"]}))
    for path, opts in [("/nonexistent/dir/t.mcap", ""), ("", ""), ("{tmp}/t.mcap", "{"), ("{tmp}/t.mcap", '{"x":1}'),
                       ("{tmp}/t.mcap", '{"mesh_interval":-1}'), ("{tmp}/t.mcap", '{"flush_interval_s":1e300}')]:
        names = ["trace", "mesh_interval", "flush_interval_s", "options", "x", "path"]
        cases.append(("capi", f"trace_open {path!r} {opts!r}", {"trace": path, "options": opts, "names": names}))
    for fn in ["do_step", "run_steps", "get_time", "state_size", "state_load", "trace_open", "set_wall_velocity",
               "get_output", "last_error", "free"]:
        cases.append(("capi", f"NULL sim to capsule_{fn}", {"null": fn, "names": ["NULL", "null"]}))
    return cases


def capi_lib():
    lib = ctypes.CDLL(str(LIB))
    P = ctypes.c_void_p
    lib.capsule_init.argtypes = [ctypes.c_char_p, ctypes.POINTER(P), ctypes.c_char_p, ctypes.c_size_t]
    lib.capsule_free.argtypes = [P]
    lib.capsule_do_step.argtypes = [P, ctypes.c_double]
    lib.capsule_run_steps.argtypes = [P, ctypes.c_uint64]
    lib.capsule_set_wall_velocity.argtypes = [P, ctypes.c_double]
    lib.capsule_set_pressure_drop.argtypes = [P, ctypes.c_double]
    lib.capsule_get_time.argtypes = [P, ctypes.POINTER(ctypes.c_double)]
    lib.capsule_get_output.argtypes = [P, ctypes.c_size_t, ctypes.POINTER(ctypes.c_double), ctypes.c_size_t,
                                       ctypes.POINTER(ctypes.c_size_t)]
    lib.capsule_last_error.argtypes = [P]
    lib.capsule_last_error.restype = ctypes.c_char_p
    lib.capsule_status_str.restype = ctypes.c_char_p
    lib.capsule_state_size.argtypes = [P, ctypes.POINTER(ctypes.c_size_t)]
    lib.capsule_state_save.argtypes = [P, ctypes.c_char_p, ctypes.c_size_t, ctypes.POINTER(ctypes.c_size_t)]
    lib.capsule_state_load.argtypes = [P, ctypes.c_char_p, ctypes.c_size_t]
    lib.capsule_trace_open.argtypes = [P, ctypes.c_char_p, ctypes.c_char_p]
    lib.capsule_trace_close.argtypes = [P]
    return lib


def capi_run(lib, spec, tmp):
    """(accepted, message) of one C ABI case."""
    P = ctypes.c_void_p
    err = ctypes.create_string_buffer(512)

    def init(text):
        sim = P()
        st = lib.capsule_init(None if text is None else text.encode(), ctypes.byref(sim), err, len(err))
        return st, sim

    def last(sim, st):
        m = lib.capsule_last_error(sim)
        return st == 0, (m.decode() if m else "") or lib.capsule_status_str(st).decode()

    if "scene" in spec:
        st, sim = init(spec["scene"])
        if st == 0:
            lib.capsule_free(sim)
        return st == 0, err.value.decode(errors="replace")
    if "null" in spec:
        fn, d, n = spec["null"], ctypes.c_double(), ctypes.c_size_t()
        st = {"do_step": lambda: lib.capsule_do_step(None, 0.1), "run_steps": lambda: lib.capsule_run_steps(None, 1),
              "get_time": lambda: lib.capsule_get_time(None, ctypes.byref(d)),
              "state_size": lambda: lib.capsule_state_size(None, ctypes.byref(n)),
              "state_load": lambda: lib.capsule_state_load(None, b"x", 1),
              "trace_open": lambda: lib.capsule_trace_open(None, b"/tmp/x.mcap", None),
              "set_wall_velocity": lambda: lib.capsule_set_wall_velocity(None, 1.0),
              "get_output": lambda: lib.capsule_get_output(None, 0, ctypes.byref(d), 1, ctypes.byref(n)),
              "last_error": lambda: (lib.capsule_last_error(None), 0)[1] - 1,
              "free": lambda: (lib.capsule_free(None), 0)[1] - 1}[fn]()
        # A NULL handle must be refused with a status that says so (free and last_error: no crash).
        if fn in ("free", "last_error"):
            return False, "NULL handled"
        return st == 0, lib.capsule_status_str(st).decode()
    st, sim = init(json.dumps(TINY))
    assert st == 0, err.value
    try:
        if "step" in spec:
            return last(sim, lib.capsule_do_step(sim, spec["step"]))
        if "run_steps" in spec:
            return last(sim, lib.capsule_run_steps(sim, spec["run_steps"]))
        if "input" in spec:
            return last(sim, getattr(lib, "capsule_" + spec["input"])(sim, spec["value"]))
        if "state" in spec:
            n = ctypes.c_size_t()
            lib.capsule_state_size(sim, ctypes.byref(n))
            buf = ctypes.create_string_buffer(n.value)
            lib.capsule_state_save(sim, buf, n.value, ctypes.byref(n))
            good, kind = buf.raw[:n.value], spec["state"]
            if kind != "other scene":
                bad = corrupt(good, kind)
            else:
                st2, other = init(json.dumps({**TINY, "radius": 4}))
                lib.capsule_state_size(other, ctypes.byref(n))
                buf = ctypes.create_string_buffer(n.value)
                lib.capsule_state_save(other, buf, n.value, ctypes.byref(n))
                lib.capsule_free(other)
                bad = buf.raw[:n.value]
            return last(sim, lib.capsule_state_load(sim, bad, len(bad)))
        if "trace" in spec:
            path = spec["trace"].replace("{tmp}", tmp)
            r = last(sim, lib.capsule_trace_open(sim, path.encode(), spec["options"].encode()))
            lib.capsule_trace_close(sim)
            return r
    finally:
        lib.capsule_free(sim)
    raise ValueError(spec)


def corrupt(good, kind):
    """Saved-state bytes damaged in one of the sweep's ways."""
    good = bytearray(good)
    if kind == "empty":
        return b""
    if kind == "garbage":
        return bytes(range(256)) * 8
    if kind == "truncated":
        return bytes(good[: len(good) // 2])
    if kind == "flipped":
        good[len(good) // 3] ^= 0x40
    elif kind == "huge length":
        good[12:20] = (2 ** 63).to_bytes(8, "little")
    return bytes(good)


# -------------------------------------------------------------------------------- FMU worker

FMU_REALS = ["radius", "G", "Re", "viscosity_ratio", "C_a", "C_A", "C_V", "offset_z", "nu"]
FMU_INTS = ["mesh_level", "Lx", "Ly", "Lz"]


def fmu_cases():
    cases = []
    for p in FMU_REALS:
        for v in ["1e300", "-1e300", "nan", "inf", "-inf", "-1", "1e-300"]:
            cases.append(("fmu", f"{p}={v}", {"set": p, "value": float(v), "names": [p]}))
    for p in FMU_INTS:
        for v in [-1, 2 ** 31 - 1, 100000, 1, 3]:
            cases.append(("fmu", f"{p}={v}", {"set": p, "value": v, "names": [p, "domain"]}))
    for h in ["1e300", "nan", "inf", "-1", "-1e-300", "1e9"]:
        cases.append(("fmu", f"doStep h={h}", {"h": float(h), "names": ["h", "dt", "step"]}))
    for kind in ["empty", "garbage", "truncated", "flipped", "huge length"]:
        cases.append(("fmu", f"deSerializeFMUstate {kind}", {"state": kind, "names": ["state", "snapshot"]}))
    for v in ["/nonexistent/dir/t.mcap"]:
        cases.append(("fmu", f"trace_path={v}", {"set": "trace_path", "value": v, "names": ["trace_path"]}))
    return cases


class FmuWorker:
    def __init__(self):
        import fmpy
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
        from fmpy.fmi2 import fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE
        from fmpy.logging import addLoggerProxy
        self.dir = extract(str(FMU))
        self.md = read_model_description(self.dir)
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.messages = []

        def log(env, instance, status, category, message):
            self.messages.append(message.decode(errors="replace"))

        self._log = fmi2CallbackLoggerTYPE(log)
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = self._log
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(fmpy.calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(fmpy.free)
        addLoggerProxy(ctypes.byref(self.callbacks))
        self.FMU2Slave = FMU2Slave

    def run(self, spec, tmp):
        self.messages.clear()
        s = self.FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir,
                           modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName="hostile")
        s.instantiate(callbacks=self.callbacks)
        ok = True
        try:
            s.setupExperiment(startTime=0.0)
            s.enterInitializationMode()
            tiny = {"radius": 3.0, "G": 0.1, "Re": 0.1, "nu": 0.1, "mesh_level": 1, "Lx": 16, "Ly": 12, "Lz": 16}
            if "set" in spec:
                tiny[spec["set"]] = spec["value"]
            for name, x in tiny.items():
                v = self.vars[name]
                if v.type == "Real":
                    s.setReal([v.valueReference], [float(x)])
                elif v.type == "Integer":
                    s.setInteger([v.valueReference], [int(x)])
                else:
                    s.setString([v.valueReference], [str(x)])
            s.exitInitializationMode()
            s.doStep(currentCommunicationPoint=0.0, communicationStepSize=spec.get("h", 0.01))
            if "state" in spec:
                good = bytearray(s.serializeFMUstate(s.getFMUstate()))
                s.setFMUstate(s.deSerializeFMUstate(corrupt(good, spec["state"])))
        except Exception:
            ok = False
        finally:
            try:
                s.terminate()
            except Exception:
                pass
            s.freeInstance()
        return ok, " | ".join(self.messages[-1:])


# -------------------------------------------------------------------------------- CLI worker

def cli_cases():
    cases = []
    for k in NUMBER_KEYS:
        for v in ["1e300", "-1", '"4"', "null"]:
            cases.append(("cli", f"scene {k}={v}", {"scene": scene_text(k, v), "names": [k]}))
    for m in ["", "[]", "{", "{\"radius\":4,}", "null"]:
        cases.append(("cli", f"scene file {m!r}", {"scene": m, "names": ["scene", "JSON"]}))
    for opt in ["--time", "--interval"]:
        for v in ["nan", "inf", "-1", "0", "1e300", "1e-300", "abc"]:
            cases.append(("cli", f"run {opt} {v}", {"args": ["run", "{scene}", opt + "=" + v], "names": [opt]}))
    for opt in ["--mesh-interval", "--slice-interval", "--flush-interval"]:
        for v in ["nan", "-1", "1e300"]:
            args = ["run", "{scene}", "--trace", "{tmp}/t.mcap", opt + "=" + v]
            cases.append(("cli", f"run {opt} {v}", {"args": args, "names": [opt, opt[2:].replace("-", "_")]}))
    cases.append(("cli", "--csv into a missing dir", {"args": ["run", "{scene}", "--csv", "/nonexistent/x.csv"],
                                                       "names": ["--csv"]}))
    cases.append(("cli", "--set unknown", {"args": ["run", "{scene}", "--set", "radious=4"], "names": ["radious"]}))
    cases.append(("cli", "--set no =", {"args": ["run", "{scene}", "--set", "radius"], "names": ["radius"]}))
    cases.append(("cli", "--threads 0", {"args": ["run", "{scene}", "--threads", "0"], "names": ["threads"]}))
    cases.append(("cli", "missing scene", {"args": ["run", "/nonexistent.json"], "names": ["/nonexistent.json"]}))
    for kind in ["empty", "magic only", "cut", "flipped", "chunk size", "json", "garbage"]:
        for cmd in [["replay"], ["trace", "info"], ["trace", "export", "--csv", "{tmp}/x.csv"], ["trace", "recover"]]:
            args = cmd[:2] + ["{tmp}/bad-" + kind.replace(" ", "_") + ".mcap"] + cmd[2:]
            if cmd == ["trace", "recover"]:
                args.append("{tmp}/out.mcap")
            cases.append(("cli", f"{' '.join(cmd[:2])} of a {kind} trace",
                          {"args": args, "trace": kind, "names": ["bad-", "MCAP", "trace", "recovered"]}))
    return cases


def bad_trace(kind, path, good):
    b = bytearray(good)
    if kind == "empty":
        b = bytearray()
    elif kind == "magic only":
        b = b[:8]
    elif kind == "cut":
        b = b[: len(b) // 2]
    elif kind == "flipped":
        b[len(b) // 2] ^= 0x10
    elif kind == "chunk size":
        at = b.index(b"zstd") - 12  # the first chunk's uncompressed size, before its CRC and name
        b[at - 8:at] = (2 ** 62).to_bytes(8, "little")
    elif kind == "json":
        b = bytearray(b"{\"scene\":\"shear\"}")
    elif kind == "garbage":
        b = bytearray(os.urandom(4096))
    Path(path).write_bytes(bytes(b))


class CliWorker:
    def __init__(self, tmp):
        self.scene = Path(tmp) / "tiny.json"
        self.scene.write_text(json.dumps(TINY))
        self.good = Path(tmp) / "good.mcap"
        subprocess.run([str(BIN), "run", str(self.scene), "--time", "0.02", "--interval", "0.01", "--quiet",
                        "--csv", os.devnull, "--trace", str(self.good)], check=True, capture_output=True)

    def run(self, spec, tmp):
        if "scene" in spec:
            p = Path(tmp) / "case.json"
            p.write_text(spec["scene"])
            args = ["run", str(p)]
        else:
            args = [a.replace("{scene}", str(self.scene)).replace("{tmp}", tmp) for a in spec["args"]]
        if "trace" in spec:
            bad_trace(spec["trace"], args[2] if args[0] == "trace" else args[1], self.good.read_bytes())
        if args[0] == "run":
            defaults = {"--time": "0.02", "--interval": "0.01"}
            for opt, v in defaults.items():
                if not any(a.startswith(opt) for a in args):
                    args += [opt, v]
            if not any(a.startswith("--csv") for a in args):
                args += ["--csv", os.devnull]
            args.append("--quiet")
        r = subprocess.run([str(BIN), *args], capture_output=True, text=True, timeout=CASE_LIMIT_S)
        if r.returncode < 0:
            return False, f"signal {-r.returncode}"
        lines = [line for line in r.stderr.splitlines() if "error" in line or "panicked" in line]
        return r.returncode == 0, (lines[-1] if lines else r.stderr.strip()[-300:])


# ---------------------------------------------------------------------------- worker driver

def all_cases():
    return capi_cases() + fmu_cases() + cli_cases()


def worker(front, start):
    """Runs the front end's cases from index `start`, one JSON line each."""
    tmp = tempfile.mkdtemp(prefix=f"hostile-{front}-")
    cases = [c for c in all_cases() if c[0] == front]
    run = {"capi": lambda: (lambda lib: lambda s, t: capi_run(lib, s, t))(capi_lib()),
           "fmu": lambda: FmuWorker().run, "cli": lambda: CliWorker(tmp).run}[front]()
    for k in range(start, len(cases)):
        _, case_id, spec = cases[k]
        print(json.dumps({"start": k}), flush=True)
        try:
            ok, message = run(spec, tmp)
        except subprocess.TimeoutExpired:
            print(json.dumps({"index": k, **{"id": case_id, "class": "hang"}}), flush=True)
            continue
        print(json.dumps({"index": k, **verdict(case_id, ok, message, spec["names"])}), flush=True)


def drive(front, n):
    """Runs the front end's `n` cases through workers; a dead or silent worker's case is
    classified crash or hang and a new worker resumes after it."""
    results, k = [], 0
    while k < n:
        p = subprocess.Popen([sys.executable, __file__, "--worker", front, str(k)], stdout=subprocess.PIPE,
                             stderr=subprocess.DEVNULL, text=True)
        lines = queue.Queue()
        threading.Thread(target=lambda: [lines.put(line) for line in p.stdout] + [lines.put(None)],
                         daemon=True).start()
        current = k
        while True:
            try:
                line = lines.get(timeout=CASE_LIMIT_S + 10)
            except queue.Empty:
                p.kill()
                results.append({"index": current, "class": "hang"})
                k = current + 1
                break
            if line is None:
                p.wait()
                if current < n and not any(r.get("index") == current for r in results):
                    results.append({"index": current, "class": "crash", "message": f"exit {p.returncode}"})
                k = current + 1
                break
            r = json.loads(line)
            if "start" in r:
                current = r["start"]
            else:
                results.append(r)
        p.wait()
    return results


def sweep():
    cases = all_cases()
    fronts = ["capi", "fmu", "cli"]
    counts = {"cases": len(cases)}
    report = {}
    threads, out = [], {}
    for f in fronts:
        n = sum(1 for c in cases if c[0] == f)
        t = threading.Thread(target=lambda f=f, n=n: out.__setitem__(f, drive(f, n)))
        t.start()
        threads.append(t)
    for t in threads:
        t.join()
    classes = ["clear", "accepted", "unclear", "panic", "crash", "hang"]
    for c in classes:
        counts[c] = 0
    for f in fronts:
        names = [c[1] for c in cases if c[0] == f]
        report[f] = {c: 0 for c in classes}
        report[f]["cases"] = len(names)
        for r in out[f]:
            counts[r["class"]] += 1
            report[f][r["class"]] += 1
        report[f]["defects"] = [{**r, "id": names[r["index"]]} for r in out[f]
                                if r["class"] not in ("clear", "accepted")]
    return counts, report


if __name__ == "__main__":
    if len(sys.argv) >= 4 and sys.argv[1] == "--worker":
        worker(sys.argv[2], int(sys.argv[3]))
        sys.exit(0)
    started = time.time()
    counts, report = sweep()
    print(json.dumps({"counts": counts, "fronts": report}, indent=1, ensure_ascii=False))
    print(f"{counts['cases']} cases in {time.time() - started:.1f} s", file=sys.stderr)
    if len(sys.argv) >= 3 and sys.argv[1] == "--write":
        fronts = {f: {k: v for k, v in r.items() if k != "defects"} for f, r in report.items()}
        Path(sys.argv[2]).write_text(json.dumps({"counts": counts, "fronts": fronts}, indent=1) + "\n")
