"""Benchmarks of the Python package (not tests): the cost of calling through Python on
a 0.2 s simulation, and a 16-case sweep on a Dask LocalCluster with 2 workers vs 1.

    python crates/spindle-py/benches/bench.py [--spindle target/debug/spindle] [--repeat 3]

Build the wheel and the binary in the same profile (dev is optimised: opt-level 2/3).
"""

import argparse
import json
import shutil
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[3]
CASE = REPO / "data" / "cases" / "outer-1mm.toml"


def timed(f):
    t0 = time.perf_counter()
    f()
    return time.perf_counter() - t0


def overhead(spindle, repeat, tmp):
    import spindle_dynamics as sd

    def py():
        shutil.rmtree(tmp / "py", ignore_errors=True)
        sd.simulate(CASE, duration=0.2, out=tmp / "py")

    def rust():
        shutil.rmtree(tmp / "rs", ignore_errors=True)
        subprocess.run([spindle, "simulate", CASE, "--duration", "0.2", "--out", tmp / "rs", "--quiet"], check=True,
                       capture_output=True)

    py()  # warm the file cache
    t_py, t_rs = [], []
    for _ in range(repeat):  # interleaved, so that load changes hit both alike
        t_py.append(timed(py))
        t_rs.append(timed(rust))
    a, b = statistics.median(t_py), statistics.median(t_rs)
    print(f"simulate 0.2 s with outputs: python {a:.3f} s, spindle {b:.3f} s (medians of {repeat}): "
          f"{100 * (a / b - 1):+.1f} %")
    return a, b


def dask_scaling(tmp):
    from dask.distributed import Client, LocalCluster
    from spindle_dynamics.dask import run_sweep

    s = tmp / "sweep16.toml"
    s.write_text(f'name = "bench"\nbase = "{CASE.as_posix()}"\ncombine = "grid"\nset = {{ duration = 0.05 }}\n'
                 '[[axes]]\nfield = "speed_rpm"\nvalues = [1000.0, 1500.0, 2000.0, 2500.0]\n'
                 '[[axes]]\nfield = "defects[0].length"\nvalues = [0.5e-3, 1.0e-3, 1.5e-3, 2.0e-3]\n')
    out = {}
    for n in (1, 2):
        with LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None) as lc:
            with Client(lc) as c:
                c.run(lambda: __import__("spindle_dynamics"))  # import before the clock
                out[n] = timed(lambda: run_sweep(s, tmp / f"w{n}", c))
    print(f"16-case sweep (0.05 s each): 1 worker {out[1]:.2f} s, 2 workers {out[2]:.2f} s: "
          f"{out[1] / out[2]:.2f}x")
    return out


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--spindle", default=str(REPO / "target" / "debug" / "spindle"))
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        overhead(a.spindle, a.repeat, Path(d))
        dask_scaling(Path(d))
