#!/usr/bin/env bash
# A study as a Slurm array job: task k of N runs `cannula sample --shard k/N` (the shards together
# are exactly the rows of the whole study, bit for bit). Submit: sbatch assets/jobs/slurm-sample.sh
# Read the result: pyarrow.parquet.read_table / polars.scan_parquet("study/three-tube-*.parquet").
#SBATCH --job-name=cannula-study
#SBATCH --array=0-15
#SBATCH --cpus-per-task=8
#SBATCH --time=00:30:00
#SBATCH --output=%x-%a.log
set -euo pipefail
N=${SLURM_ARRAY_TASK_COUNT:-16}
K=${SLURM_ARRAY_TASK_ID:?run under sbatch}
COUNT=${COUNT:-10000000}   # rows of the whole study
OUT=${OUT:-study}
mkdir -p "$OUT"
# cannula uses every CPU it is given (rayon); keep it to the allocation.
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
"${CANNULA:-cannula}" sample three-tube --count "$COUNT" --beta-span-mm 10 --seed 7 \
  --shard "$K/$N" -o "$OUT/three-tube-$K-of-$N.parquet"
