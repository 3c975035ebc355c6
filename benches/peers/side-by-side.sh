#!/usr/bin/env bash
# cannula beside the Vanderbilt reference kinematics and TIMClab's model on one robot and walk,
# with and without a tip force, in one run on this machine (issue 25, item 1).
#
#   benches/peers/side-by-side.sh MEX_CHECKOUT TIMCLAB_CHECKOUT [SCRATCH] [ROWS] [REPS] [ROUNDS]
#
# (either checkout may be given as - to leave that peer out)
#
# MEX_CHECKOUT: a local checkout of github.com/medlabprojects/ConcentricTubeMexLibrary. Its
# ReferenceCannulaKinematics headers and sources are copied into SCRATCH (default: a fresh
# temporary folder) and built there with cannula's harness benches/peers/vanderbilt_walk.cpp;
# nothing of theirs enters this repository. One constant is changed in the scratch copy: the
# width of the mollifier their Tube puts on each curve's ends (1 mm, centred on the curve's
# start and on the tube's end) is set to 1 nm, so both codes solve the paper's robot with sharp
# curve ends (the two converged solutions then agree to ~1e-9 m, which the report shows).
# TIMCLAB_CHECKOUT: a local checkout of github.com/TIMClab-CAMI/Modeling-and-Control-of-Concentric-
# Tube-Continuum-Robots; its src/ (without the plot) is built with benches/peers/timclab_walk.cpp
# once per nIntPoints (their compile-time RK4 nodes per segment, set in the scratch copy's
# ctrConstants.h: 2 as shipped, then finer up to 100, where its fixed-size state matrix nears
# Eigen's stack limit; the finest is its converged solution), run on one
# thread (OMP_NUM_THREADS=1, as cannula's walk).
# Needs g++ (with OpenMP for TIMClab), Eigen 3 and Boost headers (`apt-get install libeigen3-dev libboost-dev`), python3
# and cargo. ROWS (default 400) configurations of the walk, REPS (default 5) repetitions; ROUNDS
# (default 1) alternates cannula's bench and the Vanderbilt harness that many times (this box's
# speed drifts by 2x within minutes) and the report takes each setting's median over the rounds.
set -euo pipefail
usage="usage: side-by-side.sh MEX_CHECKOUT TIMCLAB_CHECKOUT [SCRATCH] [ROWS] [REPS] [ROUNDS]"
mex=${1:?$usage}
timclab=${2:?$usage}
scratch=${3:-$(mktemp -d)}
rows=${4:-400}
reps=${5:-5}
rounds=${6:-1}
repo=$(cd "$(dirname "$0")/../.." && pwd)
mkdir -p "$scratch/run"
[ -d /usr/include/eigen3/Eigen ] || { echo "no Eigen 3: apt-get install libeigen3-dev" >&2; exit 1; }
# Build everything first: nothing compiles while anything is timed.
if [ "$mex" != - ]; then
  src=$(cd "$mex" && pwd)/ReferenceCannulaKinematics
  [ -f "$src/Kinematics.h" ] || { echo "no $src/Kinematics.h: not a ConcentricTubeMexLibrary checkout" >&2; exit 1; }
  [ -d /usr/include/boost/mpl ] || { echo "no Boost headers: apt-get install libboost-dev" >&2; exit 1; }
  mkdir -p "$scratch/mex"
  cp "$src"/*.h "$src"/*.cpp "$scratch/mex/"
  grep -q 'm_uChi(tL,L,1.0e-3)' "$scratch/mex/Tube.h" || { echo "Tube.h: the mollifier width 1.0e-3 is not where expected" >&2; exit 1; }
  sed -i 's/m_uChi(tL,L,1.0e-3)/m_uChi(tL,L,1.0e-9)/' "$scratch/mex/Tube.h"
  # (-include iterator: their TaggedInterval.h uses std::ostream_iterator without including it.)
  g++ -O3 -DNDEBUG -std=c++14 -include iterator -I"$scratch/mex" -I/usr/include/eigen3 \
    "$repo/benches/peers/vanderbilt_walk.cpp" "$scratch/mex/Rk8_Coeffs.cpp" "$scratch/mex/TaggedInterval.cpp" \
    -o "$scratch/vanderbilt_walk"
fi
nodes="2 5 10 20 40 100"
if [ "$timclab" != - ]; then
  tsrc=$(cd "$timclab" && pwd)/src
  [ -f "$tsrc/CtrModel.h" ] || { echo "no $tsrc/CtrModel.h: not a TIMClab checkout" >&2; exit 1; }
  if [ -d "$tsrc/../Library/eigen-3.4.0/Eigen" ]; then teigen=$tsrc/../Library/eigen-3.4.0; else teigen=/usr/include/eigen3; fi
  for k in $nodes; do
    mkdir -p "$scratch/timclab-$k"
    cp "$tsrc"/*.cpp "$tsrc"/*.h "$scratch/timclab-$k/"
    rm -f "$scratch/timclab-$k/plotCtr.cpp"   # gnuplot and Boost only draw
    grep -q 'nIntPoints = 2;' "$scratch/timclab-$k/ctrConstants.h" || { echo "ctrConstants.h: nIntPoints = 2 not found" >&2; exit 1; }
    sed -i "s/nIntPoints = 2;/nIntPoints = $k;/" "$scratch/timclab-$k/ctrConstants.h"
    g++ -O3 -DEIGEN_NO_DEBUG -fopenmp -I"$scratch/timclab-$k" -I"$teigen" "$scratch/timclab-$k"/*.cpp \
      "$repo/benches/peers/timclab_walk.cpp" -o "$scratch/timclab_walk-$k"
  done
fi
(cd "$repo" && cargo bench -q -p cannula-core --bench peers --no-run)
echo "machine: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(nproc) cores; $(date -u +%F)"
: > "$scratch/timings.txt"
for _ in $(seq "$rounds"); do
  (cd "$repo" && cargo bench -q -p cannula-core --bench peers -- --write "$scratch/run" --rows "$rows" --reps "$reps") \
    | tee -a "$scratch/timings.txt"
  if [ "$mex" != - ]; then "$scratch/vanderbilt_walk" "$scratch/run" "$reps" | tee -a "$scratch/timings.txt"; fi
done
if [ "$timclab" != - ]; then
  for k in $nodes; do
    OMP_NUM_THREADS=1 "$scratch/timclab_walk-$k" "$scratch/run" "$([ "$k" -ge 40 ] && echo 1 || echo "$reps")" \
      | tee -a "$scratch/timings.txt"
  done
fi
python3 "$repo/benches/peers/side_by_side.py" "$scratch/run" "$scratch/timings.txt"
