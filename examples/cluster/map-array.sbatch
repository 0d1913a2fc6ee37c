#!/bin/sh
# A 100 x 100 map of paper-fig as a Slurm job array: task K computes shard K/8 (the array
# counts from 0, as --shard does); a job that depends on the whole array merges the shards
# (README.md, "Where it works: maps").
#
#   sh examples/cluster/map-array.sbatch      # submits the array, then the merge after it
#
# funnelras must be on PATH on the compute nodes and the working directory shared.
#SBATCH --job-name=funnelras-map
#SBATCH --array=0-7
#SBATCH --cpus-per-task=2
#SBATCH --time=00:30:00
#SBATCH --output=funnelras-map-%A_%a.log
set -eu

SHARDS=8
SCENARIO=${SCENARIO:-examples/paper-fig.json}
GRID=${GRID:-100}
OUT=${OUT:-maps}

if [ -z "${SLURM_ARRAY_TASK_ID:-}" ]; then
  # Run with sh, not as an array task: submit the array, then the merge after it.
  mkdir -p "$OUT"
  array=$(sbatch --parsable "$0")
  sbatch --dependency="afterok:$array" --job-name=funnelras-merge --ntasks=1 \
    --output=funnelras-merge-%j.log \
    --wrap="funnelras merge $OUT/shard-*.json -o $OUT/map.json"
  exit 0
fi

funnelras map "$SCENARIO" --grid "$GRID" --threads "${SLURM_CPUS_PER_TASK:-1}" --quiet \
  --shard "$SLURM_ARRAY_TASK_ID/$SHARDS" -o "$OUT/shard-$SLURM_ARRAY_TASK_ID.json"
