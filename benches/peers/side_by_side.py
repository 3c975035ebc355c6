#!/usr/bin/env python3
"""Joins one side-by-side run (benches/peers/side-by-side.sh): each solver setting's tips along
the walk against that code's own converged solution (cannula: RK6 at a 20 um step; a peer: its
finest setting), its time per solve, and the ratios at equal accuracy; and how far the codes'
converged solutions lie apart (the models' difference). Standard library only.

    side_by_side.py DIR TIMINGS   (TIMINGS: the lines `who,model,setting,...,us[,passes]`;
                                   a setting timed in several rounds: its median, the range shown)

For each cannula setting and each peer, "equal accuracy" is the fastest peer setting whose
largest tip error is no larger than cannula's (the peer gets the benefit of the doubt), and
"at 1e-9 m" the fastest setting of each within 1e-9 m."""
import math
import os
import sys


def tips(path):
    with open(path) as f:
        next(f)
        return [tuple(float(v) for v in line.split(",")) for line in f if line.strip()]


def errors(a, b):
    d = sorted(math.dist(p, q) for p, q in zip(a, b))
    return d[-1], d[len(d) // 2]


def main():
    folder, timing = sys.argv[1], sys.argv[2]
    # One line per setting and round; a setting timed in several rounds keeps its median time.
    rounds = {}
    with open(timing) as f:
        for line in f:
            cells = line.strip().split(",")
            if len(cells) >= 4 and cells[0] in ("cannula", "vanderbilt", "timclab"):
                rounds.setdefault(tuple(cells[:3]), []).append(cells)
    lines = []
    for timed in rounds.values():
        col = 4 if timed[0][0] == "cannula" else 3
        timed.sort(key=lambda c: float(c[col]))
        lines.append(timed[len(timed) // 2])
    spread = {k: [float(c[4 if k[0] == "cannula" else 3]) for c in v] for k, v in rounds.items() if len(v) > 1}
    # Each code against its own converged solution: cannula's 20 um RK6 reference, a peer's
    # finest setting (its largest point count), which is then not listed among the timed ones.
    finest = {}
    for who, model, setting, *_ in lines:
        if who != "cannula" and float(setting) > float(finest.get((who, model), "-1")):
            finest[(who, model)] = setting
    reference = {}
    for (who, model), setting in finest.items():
        reference[(who, model)] = tips(os.path.join(folder, f"{who}-{model}-{setting}.csv"))
    runs = []
    for cells in lines:
        who, model, setting = cells[:3]
        if finest.get((who, model)) == setting:
            continue
        us = float(cells[4] if who == "cannula" else cells[3])
        extra = cells[3] + " mm" if who == "cannula" else (cells[4] + " passes/row" if len(cells) > 4 else "")
        mine = tips(os.path.join(folder, f"{who}-{model}-{setting}.csv"))
        ref = reference.get((who, model)) or tips(os.path.join(folder, f"reference-{model}.csv"))
        worst, med = errors(mine, ref)
        cross = errors(mine, tips(os.path.join(folder, f"reference-{model}.csv")))[0]
        runs.append(dict(who=who, model=model, setting=setting, us=us, worst=worst, median=med, extra=extra, cross=cross))
    ours = {m: tips(os.path.join(folder, f"reference-{m}.csv")) for m in ("unloaded", "loaded")}
    for (who, model), ref in sorted(reference.items()):
        worst, med = errors(ref, ours[model])
        print(f"{who} {model}, converged ({finest[(who, model)]}) vs cannula's converged: tip distance "
              f"largest {worst:.2e} m, median {med:.2e} m")
        if model == "loaded" and (who, "unloaded") in reference:
            moved = lambda a, b: [tuple(x - y for x, y in zip(p, q)) for p, q in zip(a, b)]
            d = errors(moved(ref, reference[(who, "unloaded")]), moved(ours["loaded"], ours["unloaded"]))
            print(f"  tip displacement by the load, {who} vs cannula: largest difference {d[0]:.2e} m")
    for model in ("unloaded", "loaded"):
        rows = [r for r in runs if r["model"] == model]
        if not rows:
            continue
        print(f"\n## {model}\n")
        print("| code | setting | | largest / median tip error against its own converged solution [m] | largest against cannula's [m] | µs per solve |")
        print("|---|---|---|---|---|---|")
        for r in rows:
            times = spread.get((r["who"], model, r["setting"]))
            us = f"{r['us']:.1f}" + (f" ({min(times):.1f}–{max(times):.1f})" if times else "")
            print(f"| {r['who']} | {r['setting']} | {r['extra']} | {r['worst']:.1e} / {r['median']:.1e} | {r['cross']:.1e} | {us} |")
        ours = [r for r in rows if r["who"] == "cannula"]
        for peer in sorted({r["who"] for r in rows} - {"cannula"}):
            theirs = [r for r in rows if r["who"] == peer]
            print(f"\ncannula against {peer} ({model}), at equal accuracy:\n")
            for c in ours:
                ok = [t for t in theirs if t["worst"] <= c["worst"]]
                if not ok:
                    best = min(theirs, key=lambda t: t["worst"])
                    print(f"- cannula {c['setting']} ({c['worst']:.1e} m, {c['us']:.1f} µs): no {peer} setting "
                          f"is as accurate (its best: {best['worst']:.1e} m at {best['us']:.1f} µs, "
                          f"{best['us'] / c['us']:.1f}× cannula's time)")
                    continue
                t = min(ok, key=lambda t: t["us"])
                print(f"- cannula {c['setting']} ({c['worst']:.1e} m, {c['us']:.1f} µs) vs {peer} {t['setting']} "
                      f"({t['worst']:.1e} m, {t['us']:.1f} µs): **{t['us'] / c['us']:.1f}×**")
            at = lambda rs: min((r for r in rs if r["worst"] <= 1e-9), key=lambda r: r["us"], default=None)
            c, t = at(ours), at(theirs)
            if c and t:
                print(f"- at 1e-9 m: cannula {c['us']:.1f} µs ({c['setting']}), {peer} {t['us']:.1f} µs "
                      f"({t['setting']}): **{t['us'] / c['us']:.1f}×**")


main()
