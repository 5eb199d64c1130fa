"""Side-by-side benchmark of our fluid step against lbmpy's generated kernels, interleaved.

    bash examples/peer/run.sh [ROUNDS [STEPS]]     (sets up the venv, builds, runs this)

Each round times, for 1 and 2 threads and for f64 and f32, in an order that is reversed on
every other round: our fluid on the fully periodic 120 x 60 x 120 box (the peer's problem)
and on the walled shear box (the product's case), and lbmpy's D3Q15 and D3Q19 SRT kernels
on the periodic box (one generated kernel per stencil and precision, kept in a worker
process). The machine's STREAM triad bandwidth is measured in the same run, first and last.

Writes docs/data/peer_bench.csv (every sample), docs/data/peer_bench.json (median, min and
max MLUPS per case, bytes per node, fraction of the triad roofline, ratios ours/peer), the
same tables as markdown in docs/data/peer_bench.md, and the chart docs/peer_bench.png. Only ratios within this run mean anything on a shared machine.
"""

import csv
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
OURS = ROOT / "target" / "release" / "examples" / "peer_ours"
WORKER = Path(__file__).with_name("lbmpy_worker.py")
# Bytes moved per node update: ours reads and writes p and u (4 values); a two-lattice
# pull kernel reads Q and writes Q distribution values.
VALUES_PER_NODE = {"capsule-lbm": 8, "lbmpy D3Q15": 30, "lbmpy D3Q19": 38}
SIZE = {"f64": 8, "f32": 4}


def ours(case, precision, threads, steps):
    out = subprocess.run([str(OURS), "fluid", case, precision, str(threads), str(steps)], capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def triad(threads):
    out = subprocess.run([str(OURS), "triad", str(threads)], capture_output=True, text=True, check=True)
    return json.loads(out.stdout)["gb_per_s"]


class Peer:
    """One lbmpy worker: a generated kernel of one stencil and precision."""

    def __init__(self, stencil, precision):
        dtype = {"f64": "float64", "f32": "float32"}[precision]
        self.proc = subprocess.Popen([sys.executable, str(WORKER), stencil, dtype], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
        ready = json.loads(self.proc.stdout.readline())
        assert ready.get("ready"), ready

    def run(self, threads, steps):
        self.proc.stdin.write(f"{threads} {steps}\n")
        self.proc.stdin.flush()
        return json.loads(self.proc.stdout.readline())

    def close(self):
        self.proc.stdin.write("\n")
        self.proc.stdin.flush()
        self.proc.wait()


def key(r):
    return (r["code"], r["case"], r["precision"], r["threads"])


def summarize(samples, bandwidth):
    groups = {}
    for r in samples:
        groups.setdefault(key(r), []).append(r["mlups"])
    rows = []
    for (code, case, precision, threads), v in sorted(groups.items()):
        bytes_per_node = VALUES_PER_NODE[code] * SIZE[precision]
        median = statistics.median(v)
        roof = bandwidth[threads] * 1e3 / bytes_per_node
        rows.append(
            dict(code=code, case=case, precision=precision, threads=threads, n=len(v), median=median, min=min(v), max=max(v),
                 bytes_per_node=bytes_per_node, roofline_mlups=roof, roofline_fraction=median / roof)
        )
    ratios = []
    for precision in ("f64", "f32"):
        for threads in (1, 2):
            # Round by round: ours and the peer timed back to back.
            for case in ("periodic", "shear"):
                a = [r["mlups"] for r in samples if key(r) == ("capsule-lbm", case, precision, threads)]
                b = [r["mlups"] for r in samples if key(r) == ("lbmpy D3Q15", "periodic", precision, threads)]
                per_round = [x / y for x, y in zip(a, b)]
                ratios.append(dict(ours=case, peer="lbmpy D3Q15", precision=precision, threads=threads,
                                   median=statistics.median(per_round), min=min(per_round), max=max(per_round)))
    return rows, ratios


def chart(rows, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    codes = [("capsule-lbm", "periodic"), ("capsule-lbm", "shear"), ("lbmpy D3Q15", "periodic"), ("lbmpy D3Q19", "periodic")]
    groups = [(p, t) for p in ("f64", "f32") for t in (1, 2)]
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 4.5))
    width = 0.2
    for k, (code, case) in enumerate(codes):
        sel = [next((r for r in rows if (r["code"], r["case"], r["precision"], r["threads"]) == (code, case, p, t)), None) for p, t in groups]
        xs = [g + (k - 1.5) * width for g in range(len(groups))]
        med = [r["median"] if r else 0 for r in sel]
        err = [[r["median"] - r["min"] if r else 0 for r in sel], [r["max"] - r["median"] if r else 0 for r in sel]]
        label = f"{code} ({case})" if code == "capsule-lbm" else code
        ax.bar(xs, med, width, yerr=err, capsize=3, label=label)
        bx.bar(xs, [100 * r["roofline_fraction"] if r else 0 for r in sel], width, label=label)
    for a in (ax, bx):
        a.set_xticks(range(len(groups)), [f"{p}, {t} thr" for p, t in groups])
    ax.set_ylabel("MLUPS (median; bars: min-max)")
    ax.set_title("Fluid step, 120 x 60 x 120, interleaved rounds")
    bx.set_ylabel("% of the triad roofline (bytes per node x MLUPS / triad)")
    bx.set_title("Memory roofline used")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def markdown(meta, rows, ratios):
    """The run's tables for docs/performance.md."""
    triad = ", ".join(f"{t} thread(s) {max(v):.1f} GB/s" for t, v in meta["triad_gb_per_s"].items())
    out = [
        f"Run of `bash examples/peer/run.sh {meta['rounds']} {meta['steps']}` at commit {meta['commit']}, {meta['started']} UTC, "
        f"{meta['cpu']} ({meta['cores']} cores), load average {meta['load_start']:.1f} at the start and {meta['load_end']:.1f} at the end; "
        f"STREAM triad {triad}.",
        "",
        "| code | case | precision | threads | MLUPS median (min–max) | bytes/node | % of triad roofline |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        out.append(
            f"| {r['code']} | {r['case']} | {r['precision']} | {r['threads']} | {r['median']:.1f} ({r['min']:.1f}–{r['max']:.1f}) "
            f"| {r['bytes_per_node']} | {100 * r['roofline_fraction']:.1f} |"
        )
    out += ["", "| ours / lbmpy D3Q15 (same round) | precision | threads | median (min–max) |", "|---|---|---|---|"]
    for q in ratios:
        out.append(f"| capsule-lbm {q['ours']} | {q['precision']} | {q['threads']} | {q['median']:.2f} ({q['min']:.2f}–{q['max']:.2f}) |")
    return "\n".join(out) + "\n"


def main():
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 5
    steps = int(sys.argv[2]) if len(sys.argv) > 2 else 100
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True).stdout.strip()
    cpu = next((l.split(":", 1)[1].strip() for l in Path("/proc/cpuinfo").read_text().splitlines() if l.startswith("model name")), platform.processor())
    meta = dict(commit=commit, cpu=cpu, cores=os.cpu_count(), rounds=rounds, steps=steps, load_start=os.getloadavg()[0], started=time.strftime("%Y-%m-%d %H:%M:%S"))
    print(f"# {meta}", flush=True)
    bandwidth = {t: [triad(t)] for t in (1, 2)}
    peers = {(s, p): Peer(s, p) for s in ("D3Q15", "D3Q19") for p in ("f64", "f32")}
    samples = []
    for r in range(rounds):
        for threads in (1, 2):
            for precision in ("f64", "f32"):
                jobs = [
                    lambda: ours("periodic", precision, threads, steps),
                    lambda: peers[("D3Q15", precision)].run(threads, steps),
                    lambda: ours("shear", precision, threads, steps),
                    lambda: peers[("D3Q19", precision)].run(threads, steps),
                ]
                for job in jobs if r % 2 == 0 else reversed(jobs):
                    s = job()
                    s["round"] = r
                    samples.append(s)
                    print(json.dumps(s), flush=True)
    for p in peers.values():
        p.close()
    for t in (1, 2):
        bandwidth[t].append(triad(t))
    meta["load_end"] = os.getloadavg()[0]
    meta["triad_gb_per_s"] = {t: v for t, v in bandwidth.items()}
    best = {t: max(v) for t, v in bandwidth.items()}
    rows, ratios = summarize(samples, best)
    data = ROOT / "docs" / "data"
    with open(data / "peer_bench.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["round", "code", "case", "precision", "threads", "steps", "seconds", "mlups"])
        w.writeheader()
        for s in samples:
            w.writerow({k: s[k] for k in w.fieldnames})
    (data / "peer_bench.json").write_text(json.dumps(dict(meta=meta, cases=rows, ratios=ratios), indent=1) + "\n")
    chart(rows, ROOT / "docs" / "peer_bench.png")
    (data / "peer_bench.md").write_text(markdown(meta, rows, ratios))
    print(f"{'code':<14} {'case':<9} {'prec':<4} {'thr':>3} {'median':>8} {'min':>8} {'max':>8} {'B/node':>7} {'roof %':>7}")
    for r in rows:
        print(f"{r['code']:<14} {r['case']:<9} {r['precision']:<4} {r['threads']:>3} {r['median']:8.1f} {r['min']:8.1f} {r['max']:8.1f} {r['bytes_per_node']:7d} {100 * r['roofline_fraction']:7.1f}")
    for q in ratios:
        print(f"ours ({q['ours']}) / {q['peer']}, {q['precision']}, {q['threads']} thr: median {q['median']:.2f} (min {q['min']:.2f}, max {q['max']:.2f})")


if __name__ == "__main__":
    main()
