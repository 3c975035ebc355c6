"""TIMClab's line-tracking demo beside `cannula reach --path`, in one run (called by
timclab-line.sh with the scratch folder holding timclab.csv, the cannula binary and the scene).

Both start from beta = (-100, -200, -300) mm, alpha = 0 and move the tip 20 mm towards +x and
+y. TIMClab's controller (generalised damped least squares at 40 Hz, gain 0.1) converges to
0.1 mm of the end point; cannula follows the straight line through as many equally spaced
targets as TIMClab took control steps on one stable branch, converging at each target or taking
one resolved-rate step per target (--steps-per-target 1), its solves at 1e-10 m or 1e-5 m. Reported: the
largest distance of the tip from the line, the error at the end, the time per control step,
and the stability margin along both trajectories (cannula's measure evaluated at TIMClab's
actuator values: min det of the Jacobi field matrix, 0 at a fold)."""
import csv, json, math, os, re, subprocess, sys, time


def segment_distance(p, a, b):
    ab = [b[i] - a[i] for i in range(3)]
    t = sum((p[i] - a[i]) * ab[i] for i in range(3)) / sum(v * v for v in ab)
    t = min(1.0, max(0.0, t))
    return math.dist(p, [a[i] + t * ab[i] for i in range(3)])


def run(cmd):
    t0 = time.perf_counter()
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return out, time.perf_counter() - t0


def main(scratch, cannula, scene):
    rows = []
    with open(os.path.join(scratch, "timclab.csv")) as f:
        for line in f:
            if not line.startswith(("k,", "#")):
                rows.append([float(v) for v in line.split(",")])
    steps = len(rows) - 1
    x = [r[7:10] for r in rows]
    end = [x[0][0] + 0.02, x[0][1] + 0.02, x[0][2]]
    t_dev = max(segment_distance(p, x[0], end) for p in x)
    t_end = math.dist(x[-1], end)
    t_it = sum(r[10] for r in rows[1:]) / steps

    # cannula's stability margin at TIMClab's actuator values (and its tip there).
    text = open(scene).read()
    configs = ",\n".join(
        "  {{ alpha_deg = [{}, {}, {}], beta_mm = [{}, {}, {}] }}".format(
            *[math.degrees(r[k]) for k in (6, 5, 4)], *[r[k] * 1e3 for k in (3, 2, 1)])
        for r in rows)
    text = re.sub(r"\[actuation\].*", "[actuation]\nalpha_deg = [0.0, 0.0, 0.0]\nbeta_mm = [-100.0, -200.0, -300.0]\n"
                  "configurations = [\n" + configs + "\n]\n", text, flags=re.S)
    at_theirs = os.path.join(scratch, "timclab-q.toml")
    open(at_theirs, "w").write(text + "\n[loads]\ntip_force_n = [0.0, 0.0, 0.0]\n")
    report = json.loads(run([cannula, "solve", at_theirs, "--format", "json"])[0])
    eqs = [m["equilibria"][m["selected"]] for s in report["steps"] for m in s["models"]]
    t_margin = min(e["min_stability_measure"] for e in eqs)
    t_stable = all(e["stable"] for e in eqs)
    t_model = max(math.dist(e["tip_m"], p) for e, p in zip(eqs, x))

    # cannula on the same line from its own start tip, as many targets as TIMClab's steps.
    start = eqs[0]["tip_m"]
    line_end = [start[0] + 0.02, start[1] + 0.02, start[2]]
    def write(name, points):
        path = os.path.join(scratch, name)
        with open(path, "w") as f:
            f.write("x_mm,y_mm,z_mm\n")
            for p in points:
                f.write(",".join(repr(1e3 * v) for v in p) + "\n")
        return path

    line = [[start[i] + (line_end[i] - start[i]) * k / steps for i in range(3)] for k in range(steps + 1)]
    # For the timing: the line out and back five times (550 steps of the same size).
    laps = line + (line[-2::-1] + line[1:]) * 4 + line[-2::-1]
    base = [cannula, "reach", scene, "--path", "--format", "json", "--targets"]
    flags = {
        "converged, 1e-10 m": ["--accuracy-m", "1e-10"],
        "converged, 1e-5 m": ["--accuracy-m", "1e-5"],
        "1 step, 1e-10 m": ["--accuracy-m", "1e-10", "--steps-per-target", "1"],
        "1 step, 1e-5 m": ["--accuracy-m", "1e-5", "--steps-per-target", "1"],
    }
    docs = {a: json.loads(run(base + [write("line.csv", line)] + f)[0]) for a, f in flags.items()}
    files = (write("laps.csv", laps), write("first.csv", line[:1]))
    # Interleaved rounds (this machine's speed drifts within minutes): each round times TIMClab's
    # loop (its median of 20) and cannula's laps and first target at both accuracies.
    theirs, ours = [], {a: [] for a in flags}
    timclab = [os.path.join(scratch, "timclab_line"), os.path.join(scratch, "parameters.csv")]
    for _ in range(5):
        out = run(timclab)[0]
        theirs.append(float(out.rsplit("# median_us_per_step,", 1)[1]))
        for a, f in flags.items():
            t_laps = run(base + [files[0]] + f)[1]
            t_first = run(base + [files[1]] + f)[1]
            ours[a].append((t_laps - t_first) / (len(laps) - 1))
    median_us = sorted(theirs)[2]
    cases = []
    for a, doc in docs.items():
        followed = doc["followed"]
        cases.append({
            "accuracy": a,
            "steps": len(followed) - 1,
            "dev": max(segment_distance([v * 1e-3 for v in s["target_mm"]], start, line_end) + s["error_mm"] * 1e-3
                       for s in followed),
            "end": followed[-1]["error_mm"] * 1e-3 if doc["stopped"] is None else float("nan"),
            "margin": min(s["margin"] for s in followed),
            "per_step": sorted(ours[a])[2],
        })

    print(f"TIMClab line-tracking demo beside cannula, one run ({os.uname().nodename}, {time.strftime('%Y-%m-%d')})")
    head = "".join(f"{'cannula ' + c['accuracy']:>27}" for c in cases)
    print(f"{'':32} {'TIMClab 002_control_line':>26}{head}")
    def row(name, theirs, ours):
        print(f"{name:32} {theirs:>26}" + "".join(f"{o:>27}" for o in ours))
    row("control steps", str(steps), [str(c["steps"]) for c in cases])
    row("largest distance from the line", f"{t_dev * 1e3:.3f} mm", [f"{c['dev'] * 1e3:.2e} mm" for c in cases])
    row("error at the end of the line", f"{t_end * 1e3:.3f} mm", [f"{c['end'] * 1e3:.2e} mm" for c in cases])
    row("time per control step", f"{median_us:.1f} µs", [f"{c['per_step'] * 1e6:.1f} µs" for c in cases])
    row("control steps per second", f"{1e6 / median_us:.0f}", [f"{1 / c['per_step']:.0f}" for c in cases])
    row("smallest stability margin", f"{t_margin:.3f}", [f"{c['margin']:.3f}" for c in cases])
    row("passes a fold", "no" if t_stable and t_margin > 0 else "yes", ["no (checked each step)"] * len(cases))
    print(f"TIMClab: {t_it:.2f} Gauss-Newton iterations per step (one RK4 step per segment); its tip is up to "
          f"{t_model * 1e3:.3f} mm from cannula's converged solve at the same actuator values. Its margin is "
          "cannula's measure at its actuator values (loaded model, zero load). Times: medians of 5 interleaved rounds; "
          "TIMClab's round is the median of 20 runs of its loop per step, cannula's the CLI wall time for the line out "
          "and back 5 times (550 steps) minus a run with the first target only (process start, scene, step choice).")
    print(f"rounds: TIMClab {', '.join(f'{t:.0f}' for t in theirs)} µs; cannula "
          + "; ".join(f"{a}: " + ", ".join(f"{t * 1e6:.0f}" for t in ours[a]) + " µs" for a in flags))


if __name__ == "__main__":
    main(*sys.argv[1:4])
