"""MCAP traces written by the CLI, read with the official `mcap` reader from PyPI (CRCs
validated), every message validated against its own schema (jsonschema), the Foxglove schemas
checked field by field against the published definitions, a killed writer's file read up to
its last complete chunk, and replay/info/export through the CLI.

Needs the release binary: `cargo build --release` (or set CAPSULE_LBM to its path).
"""

import base64
import csv
import json
import math
import os
import signal
import struct
import subprocess
import time
from pathlib import Path

import jsonschema
import pytest
from mcap.reader import make_reader
from mcap.records import Channel, Message
from mcap.stream_reader import StreamReader

ROOT = Path(__file__).resolve().parents[2]
BIN = Path(os.environ.get("CAPSULE_LBM", ROOT / "target" / "release" / "capsule-lbm"))

# φ on (as an output) so that /slice carries two fields and /outputs a finite phi_total.
SCENE = {"scene": "shear", "radius": 4, "domain": [24, 16, 24], "G": 0.1, "Re": 0.1, "nu": 0.1,
         "mesh_level": 2, "threads": 2, "phase_field": "on", "equilibration_steps": 0}
STRAIN_RANGE = 0.2  # src/trace/writer.rs STRAIN_COLOUR_RANGE

# ---------------------------------------------------------------------------------------------
# The published Foxglove schemas (github.com/foxglove/schemas, schemas/jsonschema/*.json),
# written out here field by field: name -> JSON type; "Name" = nested object of that title,
# "[X]" = array of X, "enum" = integer enumeration (oneOf const), "bytes" = base64 string.
FOXGLOVE = {
    "time": {"sec": "integer", "nsec": "integer"},
    "duration": {"sec": "integer", "nsec": "integer"},
    "foxglove.Vector2": {"x": "number", "y": "number"},
    "foxglove.Vector3": {"x": "number", "y": "number", "z": "number"},
    "foxglove.Point3": {"x": "number", "y": "number", "z": "number"},
    "foxglove.Quaternion": {"x": "number", "y": "number", "z": "number", "w": "number"},
    "foxglove.Pose": {"position": "foxglove.Vector3", "orientation": "foxglove.Quaternion"},
    "foxglove.Color": {"r": "number", "g": "number", "b": "number", "a": "number"},
    "foxglove.KeyValuePair": {"key": "string", "value": "string"},
    "foxglove.SceneUpdate": {"deletions": "[foxglove.SceneEntityDeletion]", "entities": "[foxglove.SceneEntity]"},
    "foxglove.SceneEntityDeletion": {"timestamp": "time", "type": "enum", "id": "string"},
    "foxglove.SceneEntity": {
        "timestamp": "time", "frame_id": "string", "id": "string", "lifetime": "duration",
        "frame_locked": "boolean", "metadata": "[foxglove.KeyValuePair]",
        "arrows": "[foxglove.ArrowPrimitive]", "cubes": "[foxglove.CubePrimitive]",
        "spheres": "[foxglove.SpherePrimitive]", "cylinders": "[foxglove.CylinderPrimitive]",
        "lines": "[foxglove.LinePrimitive]", "triangles": "[foxglove.TriangleListPrimitive]",
        "texts": "[foxglove.TextPrimitive]", "models": "[foxglove.ModelPrimitive]",
    },
    "foxglove.ArrowPrimitive": {"pose": "foxglove.Pose", "shaft_length": "number", "shaft_diameter": "number",
                                "head_length": "number", "head_diameter": "number", "color": "foxglove.Color"},
    "foxglove.CubePrimitive": {"pose": "foxglove.Pose", "size": "foxglove.Vector3", "color": "foxglove.Color"},
    "foxglove.SpherePrimitive": {"pose": "foxglove.Pose", "size": "foxglove.Vector3", "color": "foxglove.Color"},
    "foxglove.CylinderPrimitive": {"pose": "foxglove.Pose", "size": "foxglove.Vector3", "bottom_scale": "number",
                                   "top_scale": "number", "color": "foxglove.Color"},
    "foxglove.LinePrimitive": {"type": "enum", "pose": "foxglove.Pose", "thickness": "number",
                               "scale_invariant": "boolean", "points": "[foxglove.Point3]", "color": "foxglove.Color",
                               "colors": "[foxglove.Color]", "indices": "[integer]"},
    "foxglove.TriangleListPrimitive": {"pose": "foxglove.Pose", "points": "[foxglove.Point3]", "color": "foxglove.Color",
                                       "colors": "[foxglove.Color]", "indices": "[integer]"},
    "foxglove.TextPrimitive": {"pose": "foxglove.Pose", "billboard": "boolean", "font_size": "number",
                               "scale_invariant": "boolean", "color": "foxglove.Color", "text": "string"},
    "foxglove.ModelPrimitive": {"pose": "foxglove.Pose", "scale": "foxglove.Vector3", "color": "foxglove.Color",
                                "override_color": "boolean", "url": "string", "media_type": "string", "data": "bytes"},
    "foxglove.Grid": {"timestamp": "time", "frame_id": "string", "pose": "foxglove.Pose", "column_count": "integer",
                      "cell_size": "foxglove.Vector2", "row_stride": "integer", "cell_stride": "integer",
                      "fields": "[foxglove.PackedElementField]", "data": "bytes"},
    "foxglove.PackedElementField": {"name": "string", "offset": "integer", "type": "enum"},
}
ENUMS = {"foxglove.SceneEntityDeletion": {"type": 2}, "foxglove.LinePrimitive": {"type": 3},
         "foxglove.PackedElementField": {"type": 9}}


def kind_of(s):
    """The field kind of a JSON schema node, in the notation of FOXGLOVE."""
    if "oneOf" in s:
        assert all(set(o) >= {"const"} and isinstance(o["const"], int) for o in s["oneOf"]), s
        return "enum"
    t = s.get("type")
    if t == "array":
        return "[" + kind_of(s["items"]) + "]"
    if t == "object":
        assert s.get("title") in FOXGLOVE, f"unknown object {s.get('title')}"
        return s["title"]
    if t == "string" and s.get("contentEncoding") == "base64":
        return "bytes"
    return t


def check_foxglove(s, seen, path="$"):
    """Checks every titled object in schema `s` against FOXGLOVE; records the titles seen."""
    if s.get("type") == "object":
        title = s["title"]
        seen.add(title)
        props = s["properties"]
        assert set(props) == set(FOXGLOVE[title]), f"{path}: {title} fields {sorted(props)}"
        for name, sub in props.items():
            assert kind_of(sub) == FOXGLOVE[title][name], f"{path}.{name}: {kind_of(sub)} != {FOXGLOVE[title][name]}"
            if name in ENUMS.get(title, {}):
                assert [o["const"] for o in sub["oneOf"]] == list(range(ENUMS[title][name]))
            check_foxglove(sub, seen, f"{path}.{name}")
    elif s.get("type") == "array":
        check_foxglove(s["items"], seen, path + "[]")


def every_field_present(schema, value, path="$"):
    """Every property an object schema names is present in the message (recursively)."""
    if schema.get("type") == "object" and "properties" in schema:
        for name, sub in schema["properties"].items():
            assert name in value, f"{path}.{name} missing"
            every_field_present(sub, value[name], f"{path}.{name}")
    elif schema.get("type") == "array" and isinstance(value, list):
        for k, v in enumerate(value[:3]):
            every_field_present(schema["items"], v, f"{path}[{k}]")


def cli(*args, check=True, timeout=300):
    r = subprocess.run([str(BIN), *map(str, args)], capture_output=True, text=True, timeout=timeout)
    assert "panicked" not in r.stderr, r.stderr
    if check:
        assert r.returncode == 0, r.stderr
    return r


@pytest.fixture(scope="module")
def trace(tmp_path_factory):
    if not BIN.exists():
        pytest.skip(f"{BIN} not built (cargo build --release)")
    d = tmp_path_factory.mktemp("trace")
    scene = d / "scene.json"
    scene.write_text(json.dumps(SCENE))
    path = d / "run.mcap"
    cli("run", scene, "--time", "0.2", "--interval", "0.05", "--quiet", "--csv", d / "run.csv",
        "--trace", path, "--mesh-interval", "0.1")
    return path


def read_all(path):
    with open(path, "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        summary = reader.get_summary()
        msgs = [(s, c, json.loads(m.data), m.log_time) for s, c, m in reader.iter_messages(log_time_order=True)]
    return summary, msgs


def test_official_reader_validates_crcs_and_schemas(trace):
    summary, msgs = read_all(trace)
    assert summary is not None and summary.statistics is not None
    topics = {c.topic: summary.statistics.channel_message_counts[c.id] for c in summary.channels.values()}
    # 0.2 t* at 0.05: outputs at open and 4 steps; inputs = open + 4 steps; mesh at 0, 0.1, 0.2;
    # slice at open and every output.
    assert topics == {"/scene": 1, "/inputs": 5, "/outputs": 5, "/membrane": 3, "/slice": 5}
    names = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
    assert names["/membrane"] == "foxglove.SceneUpdate" and names["/slice"] == "foxglove.Grid"
    times = [t for *_, t in msgs]
    assert times == sorted(times)
    assert times[-1] == 200_000_000  # t* = 0.2 -> 0.2 s
    for schema, channel, data, _ in msgs:
        assert schema.encoding == "jsonschema" and channel.message_encoding == "json"
        s = json.loads(schema.data)
        jsonschema.validators.validator_for(s).check_schema(s)
        jsonschema.validate(data, s)
        every_field_present(s, data)
    # The non-seeking (streaming) reader validates the data-section CRC as well.
    with open(trace, "rb") as f:
        n = sum(isinstance(r, Message) for r in StreamReader(f, validate_crcs=True).records)
    assert n == len(msgs)


def test_foxglove_schemas_match_the_published_ones(trace):
    summary, _ = read_all(trace)
    seen = set()
    for s in summary.schemas.values():
        if s.name.startswith("foxglove."):
            js = json.loads(s.data)
            assert js["title"] == s.name
            check_foxglove(js, seen)
    assert seen == set(FOXGLOVE), set(FOXGLOVE) - seen


def vertex_areas(points, tri):
    a = [0.0] * len(points)
    for i, j, k in tri:
        p, q, r = points[i], points[j], points[k]
        u = [q[n] - p[n] for n in range(3)]
        v = [r[n] - p[n] for n in range(3)]
        c = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
        area = 0.5 * math.sqrt(sum(x * x for x in c))
        for n in (i, j, k):
            a[n] += area / 3
    return a


def test_membrane_colours_are_area_strain(trace):
    _, msgs = read_all(trace)
    mesh = [d for s, c, d, _ in msgs if c.topic == "/membrane"]
    tri0 = mesh[0]["entities"][0]["triangles"][0]
    pts0 = [(p["x"], p["y"], p["z"]) for p in tri0["points"]]
    assert len(pts0) == 66 and len(tri0["indices"]) == 3 * 128  # octahedron level 2
    # At t* = 0 the mesh is the stress-free sphere of radius 4 at the domain centre.
    for p in pts0:
        assert math.dist(p, (12, 8, 12)) == pytest.approx(4, abs=1e-12)
    tri = [tuple(tri0["indices"][k:k + 3]) for k in range(0, len(tri0["indices"]), 3)]
    a0 = vertex_areas(pts0, tri)
    last = mesh[-1]["entities"][0]
    assert last["timestamp"] == {"sec": 0, "nsec": 200_000_000}
    t = last["triangles"][0]
    pts = [(p["x"], p["y"], p["z"]) for p in t["points"]]
    assert max(math.dist(p, q) for p, q in zip(pts, pts0)) > 0.05  # it moved
    a = vertex_areas(pts, tri)
    for c, ai, a0i in zip(t["colors"], a, a0):
        q = max(-1.0, min(1.0, (ai / a0i - 1) / STRAIN_RANGE))
        want = (1, 1 - q, 1 - q) if q >= 0 else (1 + q, 1 + q, 1)
        assert (c["r"], c["g"], c["b"], c["a"]) == pytest.approx((*want, 1), abs=1e-9)


def test_slice_is_speed_and_phi_on_mid_plane(trace):
    _, msgs = read_all(trace)
    outputs = {t: d for s, c, d, t in msgs if c.topic == "/outputs"}
    slices = [(d, t) for s, c, d, t in msgs if c.topic == "/slice"]
    g, t = slices[-1]
    assert g["column_count"] == 24 and g["cell_stride"] == 8 and g["row_stride"] == 24 * 8
    assert [f["name"] for f in g["fields"]] == ["speed", "phi"]
    raw = base64.b64decode(g["data"])
    rows = len(raw) // g["row_stride"]
    assert rows == 25  # walled z: Lz + 1 nodes
    vals = struct.unpack(f"<{len(raw) // 4}f", raw)
    speed = [[vals[2 * (r * 24 + c)] for c in range(24)] for r in range(rows)]
    phi = [[vals[2 * (r * 24 + c) + 1] for c in range(24)] for r in range(rows)]
    # No node of the slice is faster than the recorded max |u| over the whole fluid (float32).
    vmax = outputs[t]["max_velocity"]
    assert 0 < max(max(r) for r in speed[1:-1]) <= vmax * (1 + 1e-6)
    # φ is high inside the capsule (centre node x = z = 12) and low near the walls.
    assert phi[12][12] > phi[2][0] + 0.1
    assert g["pose"]["position"] == {"x": -0.5, "y": 8.0, "z": -0.5}


def test_cli_replay_info_export(trace, tmp_path):
    r = cli("replay", trace)
    assert "5 outputs bit-identical" in r.stdout
    assert "bit-identical" in cli("replay", trace, "--threads", "1").stdout
    info = cli("trace", "info", trace).stdout
    assert "/membrane" in info and "foxglove.SceneUpdate" in info and "t* = 0 .. 0.2" in info
    out = tmp_path / "e.csv"
    cli("trace", "export", trace, "--csv", out)
    rows = list(csv.DictReader(out.open()))
    _, msgs = read_all(trace)
    recorded = [d for s, c, d, _ in msgs if c.topic == "/outputs"]
    got = [r for r in rows if r["event"] == "output"]
    assert len(got) == len(recorded) == 5
    assert [float(r["time"]) for r in got] == [0.0, 0.05, 0.1, 0.15, 0.2]
    for r, d in zip(got, recorded):
        assert float(r["D_xz"]) == d["D_xz"] and float(r["phi_total"]) == d["phi_total"]
        assert [float(r[f"centroid_{a}"]) for a in "xyz"] == d["centroid"]
        assert float(r["wall_velocity"]) == 1.0
    # Garbage and foreign files: a clear error, no panic.
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(os.urandom(1000))
    r = cli("trace", "info", bad, check=False)
    assert r.returncode == 1 and "not an MCAP file" in r.stderr
    bad.write_bytes(trace.read_bytes()[:3000])
    r = cli("replay", bad, check=False)
    assert r.returncode == 1 and "truncated" in r.stderr


def test_killed_writer_file_reads_to_last_complete_chunk(tmp_path):
    if not BIN.exists():
        pytest.skip(f"{BIN} not built")
    scene = tmp_path / "scene.json"
    scene.write_text(json.dumps({**SCENE, "phase_field": "auto"}))
    path = tmp_path / "killed.mcap"
    p = subprocess.Popen([str(BIN), "run", str(scene), "--time", "1000", "--interval", "0.05", "--quiet",
                          "--csv", os.devnull, "--trace", str(path), "--flush-interval", "0.2"])
    start = time.time()
    while time.time() - start < 20 and (not path.exists() or path.stat().st_size < 30_000):
        time.sleep(0.2)
    p.send_signal(signal.SIGKILL)
    p.wait()
    assert p.returncode == -signal.SIGKILL
    msgs, topics, error = [], {}, None
    with open(path, "rb") as f:
        try:
            for r in StreamReader(f, validate_crcs=True).records:
                if isinstance(r, Channel):
                    topics[r.id] = r.topic
                if isinstance(r, Message):
                    msgs.append(r)
        except Exception as e:  # the cut: a half-written chunk or missing footer
            error = e
    assert error is not None, "a killed writer cannot have written the footer"
    outputs = [json.loads(m.data) for m in msgs if topics[m.channel_id] == "/outputs"]
    assert len(outputs) >= 1
    assert [o["steps"] for o in outputs] == [80 * k for k in range(len(outputs))]
    # The Rust reader's recovery mode agrees, and what was saved replays bit for bit.
    info = cli("trace", "info", path, "--recover").stdout
    assert f"outputs: {len(outputs)}," in info
    assert "bit-identical" in cli("replay", path, "--recover").stdout


def start_long_run(scene, path):
    """A long traced run, returned once a few chunks must have been flushed."""
    p = subprocess.Popen([str(BIN), "run", str(scene), "--time", "1000", "--interval", "0.05", "--quiet",
                          "--csv", os.devnull, "--trace", str(path), "--flush-interval", "0.2"],
                         stderr=subprocess.PIPE, text=True)
    start = time.time()
    while time.time() - start < 20 and (not path.exists() or path.stat().st_size < 30_000):
        time.sleep(0.2)
    return p


def indexed_messages(path):
    """The messages through the summary's chunk indexes (what `make_reader` does on a complete
    file), with the summary's per-channel counts."""
    with open(path, "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        summary = reader.get_summary()
        assert summary is not None and summary.chunk_indexes, f"{path}: no summary or chunk index"
        counts = {summary.channels[c].topic: n for c, n in summary.statistics.channel_message_counts.items()}
        msgs = [(c.topic, m.log_time, json.loads(m.data)) for _, c, m in reader.iter_messages()]
    return msgs, counts


@pytest.mark.parametrize("sig,status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_finishes_the_trace(tmp_path, sig, status):
    if not BIN.exists():
        pytest.skip(f"{BIN} not built")
    scene = tmp_path / "scene.json"
    scene.write_text(json.dumps(SCENE))
    path = tmp_path / "stopped.mcap"
    p = start_long_run(scene, path)
    p.send_signal(sig)
    _, err = p.communicate(timeout=60)
    assert p.returncode == status, err
    assert f"stopped by signal {int(sig)}" in err and "the trace is finished" in err
    msgs, counts = indexed_messages(path)
    outputs = [m for topic, _, m in msgs if topic == "/outputs"]
    assert len(outputs) >= 2
    # Every output time's row (80 steps apart), then the row of the step the signal stopped at.
    steps = [o["steps"] for o in outputs]
    assert steps[:-1] == [80 * k for k in range(len(outputs) - 1)]
    assert steps[-2] <= steps[-1] <= steps[-2] + 80
    assert counts["/outputs"] == len(outputs) and counts["/inputs"] == len(outputs)
    assert sum(counts.values()) == len(msgs)
    assert "bit-identical" in cli("replay", path).stdout


def test_recover_rewrites_a_killed_writers_file_into_the_head_of_a_full_run(tmp_path):
    if not BIN.exists():
        pytest.skip(f"{BIN} not built")
    scene = tmp_path / "scene.json"
    scene.write_text(json.dumps(SCENE))
    killed, recovered = tmp_path / "killed.mcap", tmp_path / "recovered.mcap"
    p = start_long_run(scene, killed)
    p.send_signal(signal.SIGKILL)
    p.communicate()
    with open(killed, "rb") as f, pytest.raises(Exception):
        make_reader(f).get_summary()  # no footer: an indexed reader cannot open it
    out = cli("trace", "recover", killed, recovered).stdout
    kept = int(out.split("kept ")[1].split()[0])
    msgs, counts = indexed_messages(recovered)
    assert len(msgs) == kept == sum(counts.values()) and kept > 5
    # The same scene run without interruption past the recovered file's last message.
    last = max(m["time"] for topic, _, m in msgs if topic == "/outputs")
    full = tmp_path / "full.mcap"
    cli("run", scene, "--time", round(last + 0.1, 10), "--interval", "0.05", "--quiet", "--csv", os.devnull,
        "--trace", full)
    reference, _ = indexed_messages(full)
    wall = "step_wall_clock_s"
    strip = [(t, lt, {k: v for k, v in m.items() if k != wall}) for t, lt, m in msgs]
    assert strip == [(t, lt, {k: v for k, v in m.items() if k != wall}) for t, lt, m in reference[:kept]]
