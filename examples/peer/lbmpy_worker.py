"""The peer's side of the benchmark (examples/peer/run.sh): lbmpy's generated SRT kernel.

    python lbmpy_worker.py STENCIL DTYPE      (STENCIL D3Q15 or D3Q19, DTYPE float64 or float32)

Generates and compiles lbmpy's kernel once, the way its documentation sets it up: a
`LatticeBoltzmannStep` on a fully periodic 120 x 60 x 120 box (two lattices, pull streaming,
fzyx structure-of-arrays, its ghost-layer copy each step), SRT, incompressible equilibrium,
pystencils' x86 AVX target with OpenMP and the vectorizer on. Then reads lines
"THREADS STEPS" from stdin; for each it sets the OpenMP thread count, runs 5 warm-up steps,
times STEPS steps and prints one JSON line with the MLUPS. An empty line ends it.
"""

import ctypes
import ctypes.util
import json
import sys
import time

import pystencils as ps
from lbmpy import LBMConfig, LBStencil, Method, Stencil
from lbmpy.lbstep import LatticeBoltzmannStep

DOMAIN = (120, 60, 120)


def main():
    stencil, dtype = sys.argv[1], sys.argv[2]
    config = ps.CreateKernelConfig(target=ps.Target.X86_AVX, default_dtype=dtype)
    config.cpu.openmp.enable = True
    config.cpu.vectorize.enable = True
    config.cpu.vectorize.assume_inner_stride_one = True
    lbm = LBMConfig(stencil=LBStencil(getattr(Stencil, stencil)), method=Method.SRT, relaxation_rate=1.6, compressible=False)
    t = time.perf_counter()
    step = LatticeBoltzmannStep(domain_size=DOMAIN, lbm_config=lbm, periodicity=(True, True, True), config=config)
    step.run(1)
    setup = time.perf_counter() - t
    gomp = ctypes.CDLL(ctypes.util.find_library("gomp") or "libgomp.so.1")
    print(json.dumps({"ready": True, "setup_seconds": setup}), flush=True)
    for line in sys.stdin:
        if not line.strip():
            break
        threads, steps = map(int, line.split())
        gomp.omp_set_num_threads(threads)
        step.run(5)
        t = time.perf_counter()
        step.run(steps)
        seconds = time.perf_counter() - t
        nodes = DOMAIN[0] * DOMAIN[1] * DOMAIN[2]
        record = {"code": f"lbmpy {stencil}", "case": "periodic", "precision": "f64" if dtype == "float64" else "f32"}
        record.update(threads=threads, steps=steps, seconds=seconds, mlups=nodes * steps / seconds / 1e6)
        print(json.dumps(record), flush=True)


if __name__ == "__main__":
    main()
