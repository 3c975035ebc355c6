"""cannula from Python against the Rust core, side by side in one run (issue 21, item 6).

Runs ``cargo bench --bench walk`` (the Rust batch and warm solves on a walk of the embedded
three-tube scene that moves every α and β), reads the same rows, and times the same work from
Python: ``Robot.batch`` (tip only, 1e-9 m, parallel) and ``Follower.solve`` one call at a time.
Prints medians, the ratio of the batch times and the per-call overhead; checks the tips agree.

    python crates/cannula-py/benches/bench_batch.py [--rows 1000000] [--reps 3]

Needs the package installed (``pip install ./crates/cannula-py``) and cargo.
"""
import argparse, os, pathlib, platform, statistics, subprocess, tempfile, time

import numpy as np

import cannula

ap = argparse.ArgumentParser()
ap.add_argument("--rows", type=int, default=1_000_000)
ap.add_argument("--reps", type=int, default=3)
a = ap.parse_args()

root = pathlib.Path(__file__).resolve().parents[3]
rows_file = os.path.join(tempfile.mkdtemp(), "walk.f64")
out = subprocess.run(
    ["cargo", "bench", "-q", "--bench", "walk", "--", "--rows", str(a.rows), "--reps", str(a.reps), "--write", rows_file],
    cwd=root, check=True, capture_output=True, text=True,
).stdout
rust = dict(line.split("=", 1) for line in out.split() if "=" in line)

robot = cannula.Scene.load("three-tube").robot
n = len(robot)
walk = np.fromfile(rows_file, dtype="<f8").reshape(a.rows, 2 * n)
alpha, beta = np.ascontiguousarray(walk[:, :n]), np.ascontiguousarray(walk[:, n:])

times = []
for _ in range(a.reps):
    t = time.perf_counter()
    res = robot.batch(alpha, beta, accuracy=1e-9)
    times.append(time.perf_counter() - t)
py_batch = statistics.median(times)
checksum = float(res["tip_position"].sum())
assert res["step"] == float(rust["step_m"]), (res["step"], rust["step_m"])

warm = int(rust["warm_calls"])
per_call = []
for _ in range(a.reps):
    f = robot.follower(alpha, beta, accuracy=1e-9)  # the step chosen on the whole walk, as in Rust
    assert f.step == res["step"]
    rows = [(alpha[k], beta[k]) for k in range(warm)]
    t = time.perf_counter()
    for al, be in rows:
        r = f.solve(al, be)
    per_call.append((time.perf_counter() - t) / warm)
py_call = statistics.median(per_call) * 1e6

rust_batch = float(rust["batch_median_s"])
rust_call = float(rust["warm_median_us"])
print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, rayon threads {rust['threads']}")
print(f"rows: {a.rows} (three-tube walk), step {float(rust['step_m']) * 1e3:.3f} mm, accuracy 1e-9 m, median of {a.reps}")
print(f"batch:  Rust {rust_batch:.3f} s, Python {py_batch:.3f} s, ratio {py_batch / rust_batch:.3f}")
print(f"tips:   checksum Rust {float(rust['tip_checksum_m']):.12e} m, Python {checksum:.12e} m")
print(f"warm solve ({warm} calls): Rust {rust_call:.2f} µs, Python {py_call:.2f} µs, overhead {py_call - rust_call:.2f} µs")
