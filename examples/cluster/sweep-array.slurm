#!/bin/bash
# A pmb sweep split across a Slurm cluster (README "Sweeps on a cluster"): one array task per
# shard, then one dependent job that merges the parts into the unsharded sweep's outputs.
#
# Submit N shards as an array of N tasks numbered 0 to N-1 (sbatch --array=0-(N-1)), then
# the merge, which starts once every task has succeeded (afterok):
#
#   N=16
#   mkdir -p logs
#   jobid=$(sbatch --parsable --array=0-$((N - 1)) examples/cluster/sweep-array.slurm)
#   sbatch --dependency=afterok:"$jobid" --job-name=pmb-merge --output=logs/merge-%j.out \
#       --wrap 'pmb merge --out sweep parts/*'
#
# Task K runs `pmb sweep ... --shard K/N --out parts/K`: every N-th cell of the grid,
# starting at cell K, written to parts/K/part-K-of-N.json. N is read from the array itself
# (SLURM_ARRAY_TASK_COUNT), so it always matches the --array range. A throttle such as
# --array=0-15%4 (4 tasks at a time) is fine; a range that does not start at 0 or has a
# step is refused below, since `pmb merge` needs every shard 0 to N-1 exactly once (it
# names the shards that are missing). To rerun failed tasks alone, give N yourself:
#
#   sbatch --array=5,9 --export=ALL,PMB_SHARDS=16 examples/cluster/sweep-array.slurm
#
# Run from the folder that is to hold parts/ and sweep/ (on a file system every node sees),
# with `pmb` on the PATH (cargo install --path . from the repository, or a full path below).

#SBATCH --job-name=pmb-sweep
#SBATCH --cpus-per-task=4
#SBATCH --time=01:00:00
#SBATCH --output=logs/sweep-%A_%a.out

set -euo pipefail

: "${SLURM_ARRAY_TASK_ID:?submit as a job array: sbatch --array=0-(N-1) $0}"
if [ -n "${PMB_SHARDS:-}" ]; then
    N=$PMB_SHARDS
else
    N=${SLURM_ARRAY_TASK_COUNT:?SLURM_ARRAY_TASK_COUNT is not set: export PMB_SHARDS=N}
    if [ "${SLURM_ARRAY_TASK_MIN:-0}" != 0 ] || [ "${SLURM_ARRAY_TASK_MAX:-}" != $((N - 1)) ]; then
        echo "error: submit the array as --array=0-$((N - 1)) (every shard 0 to N-1, no step)" >&2
        exit 2
    fi
fi

# One rayon worker per allocated core (rayon would otherwise take every core of the node).
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}

# The sweep: the same arguments in every task (a merge refuses parts of different sweeps).
pmb sweep --family tuned-quartic --theta0-deg 1:34:0.05 --beta0-deg 1:34:0.05 --verify \
    --shard "$SLURM_ARRAY_TASK_ID/$N" --out "parts/$SLURM_ARRAY_TASK_ID"
