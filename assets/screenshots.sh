#!/usr/bin/env bash
# Regenerates every picture of README.md from the current code (headless viewer, lavapipe).
# Needs the venv with rerun-sdk==0.36.3 that .ci/run creates, and mesa-vulkan-drivers.
set -euo pipefail
cd "$(dirname "$0")/.."
py="${PYTHON:-$HOME/.cache/cannula-venv/bin/python}"
shot() { "$py" assets/screenshot.py "$@"; }
shot full-overlap assets/default-scene.png --port 19881
shot partial-overlap assets/partial-overlap.png --port 19882
shot long-cannula assets/long-cannula.png --port 19883
shot three-tube assets/three-tube.png --port 19884
shot snap-sweep assets/snap-sweep.png --port 19885
shot snap-sweep assets/snap-before.png --step 139 --port 19886
shot snap-sweep assets/snap-after.png --step 140 --port 19887
shot tip-load assets/tip-load.png --step 10 --port 19889
shot helical assets/helical.png --step 12 --port 19892
shot scenes/shape-set.toml assets/shape-set.png --port 19893
if [ -d ../shared/data/dupont-ctr-em ]; then shot scenes/dupont-em.toml assets/dupont-em.png --port 19888; fi
# Inverse kinematics: TIMClab's demo line followed, and a path refused at the snap-sweep fold
# (its targets: the sweep's own bending + torsion tips, 0° … 300°).
reach=$(mktemp -d)
cargo run --release -q -- reach scenes/timclab-line.toml -o "$reach/line.rrd" >/dev/null
shot "$reach/line.rrd" assets/reach-line.png --port 19895
cargo run --release -q -- solve snap-sweep --format json > "$reach/sweep.json"
"$py" - "$reach/sweep.json" "$reach/fold.csv" <<'PY'
import json, sys
steps = json.load(open(sys.argv[1]))["steps"][:151]
with open(sys.argv[2], "w") as f:
    f.write("x_mm,y_mm,z_mm\n")
    for st in steps:
        m = next(m for m in st["models"] if m["model"] == "bending_torsion")
        f.write(",".join(repr(1e3 * v) for v in m["equilibria"][m["selected"]]["tip_m"]) + "\n")
PY
cargo run --release -q -- reach snap-sweep --targets "$reach/fold.csv" --path -o "$reach/fold.rrd" >/dev/null 2>&1
shot "$reach/fold.rrd" assets/reach-fold.png --port 19896
# A design study: tips of the snap-sweep robot over α and both tubes' curvatures, and the
# snap-free region of the design plane (the closed form's design test, per row).
study=$(mktemp -d)
cargo run --release -q -- sample snap-sweep --grid 8 --design kappa_per_m:outer=2..12 \
  --design kappa_per_m:inner=2..12 -o "$study/study.parquet" --recording "$study/study.rrd"
shot "$study/study.rrd" assets/study.png --port 19890
# The measured robot after the README's calibration.
if [ -d ../shared/data/dupont-ctr-em ]; then
  cal=$(mktemp -d)
  cargo run --release -q -- fit scenes/dupont-em.toml --register -o "$cal/calibrated.toml" \
    --params ratio,stiffness:tube3,kappa:tube1,kappa:tube2,kappa:tube3,play:tube2,play:tube3,beta_play:tube3,drag:tube1,onset:tube3,latency >/dev/null
  shot "$cal/calibrated.toml" assets/dupont-calibrated.png --port 19891
fi
# cannula from Python: the robot in a user's own recording (needs the package in the venv:
# pip install ./crates/cannula-py).
mine=$(mktemp -d)
"$py" crates/cannula-py/examples/own_recording.py "$mine/my-experiment.rrd"
shot "$mine/my-experiment.rrd" assets/python-recording.png --port 19894
