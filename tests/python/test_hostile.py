"""The hostile-input sweep (tests/hostile/sweep.py) through the C ABI, the FMU and the CLI:
every case is a clear error or accepted; none crashes, hangs, panics or gives an unclear
message. The counts are written to docs/data/hostile_sweep.json.

Needs the release build and the FMU: `cargo build --release --workspace` and `cargo fmu`.
"""

import importlib.util
import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("sweep", ROOT / "tests" / "hostile" / "sweep.py")
sweep = importlib.util.module_from_spec(spec)
spec.loader.exec_module(sweep)


def test_no_crash_hang_panic_or_unclear_message():
    for p in (sweep.LIB, sweep.FMU, sweep.BIN):
        if not p.exists():
            pytest.skip(f"{p} not built (cargo build --release --workspace; cargo fmu)")
    counts, report = sweep.sweep()
    defects = {f: r["defects"] for f, r in report.items() if r["defects"]}
    assert counts["cases"] >= 500
    assert counts["clear"] + counts["accepted"] == counts["cases"], json.dumps(defects, indent=1, ensure_ascii=False)
    for f, r in report.items():
        assert r["clear"] > r["cases"] // 2, f"{f}: {r}"
    out = {"counts": counts, "fronts": {f: {k: v for k, v in r.items() if k != "defects"} for f, r in report.items()}}
    (ROOT / "docs" / "data" / "hostile_sweep.json").write_text(json.dumps(out, indent=1) + "\n")


def test_the_classifier_tells_each_class_apart():
    v = lambda ok, m, names=("radius",): sweep.verdict("case", ok, m, list(names))["class"]
    assert v(True, "") == "accepted"
    assert v(False, "capsule_init: parameter `radius` = 1e300 is out of range: allowed [1, 10000]") == "clear"
    assert v(False, "capsule_init: invalid type: string \"4\", expected f64 at line 1 column 13") == "unclear"
    assert v(False, "fmi2DoStep: radius " + "0" * 300) == "unclear"
    assert v(False, "fmi2DoStep: radius " + "0" * 200) == "clear"  # the function's name is not counted
    assert v(False, "thread 'main' panicked at src/sim.rs:1:1: radius") == "panic"
