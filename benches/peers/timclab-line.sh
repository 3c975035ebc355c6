#!/usr/bin/env bash
# TIMClab's line-tracking demo beside `cannula reach --path`, in one run on this machine.
#
#   benches/peers/timclab-line.sh CHECKOUT [SCRATCH]
#
# CHECKOUT: a local checkout of github.com/TIMClab-CAMI/Modeling-and-Control-of-Concentric-Tube-
# Continuum-Robots (its sources are copied into SCRATCH, default a fresh temporary folder, and
# built there with cannula's harness benches/peers/timclab_line.cpp; nothing of theirs enters
# this repository). Needs g++ with OpenMP and Eigen 3 (the checkout's bundled copy, else
# `apt-get install libeigen3-dev`), python3, and cannula built in release
# (`cargo build --release`; CARGO_TARGET_DIR is honoured).
set -euo pipefail
checkout=$(cd "${1:?usage: timclab-line.sh CHECKOUT [SCRATCH]}" && pwd)
scratch=${2:-$(mktemp -d)}
repo=$(cd "$(dirname "$0")/../.." && pwd)
cannula=${CARGO_TARGET_DIR:-$repo/target}/release/cannula
[ -x "$cannula" ] || { echo "no $cannula: run cargo build --release first" >&2; exit 1; }
if [ -d "$checkout/Library/eigen-3.4.0/Eigen" ]; then eigen=$checkout/Library/eigen-3.4.0
elif [ -d /usr/include/eigen3/Eigen ]; then eigen=/usr/include/eigen3
else echo "no Eigen 3: apt-get install libeigen3-dev" >&2; exit 1; fi
mkdir -p "$scratch/src"
cp "$checkout"/src/*.cpp "$checkout"/src/*.h "$scratch/src/"
rm -f "$scratch/src/plotCtr.cpp"   # gnuplot and Boost only draw
cp "$checkout/parameters/parameters.csv" "$scratch/"
g++ -O3 -DEIGEN_NO_DEBUG -fopenmp -I"$scratch/src" -I"$eigen" "$scratch"/src/*.cpp \
  "$repo/benches/peers/timclab_line.cpp" -o "$scratch/timclab_line"
OMP_NUM_THREADS=${OMP_NUM_THREADS:-$(nproc)} "$scratch/timclab_line" "$scratch/parameters.csv" > "$scratch/timclab.csv"
python3 "$repo/benches/peers/timclab_line.py" "$scratch" "$cannula" "$repo/scenes/timclab-line.toml"
