#!/usr/bin/env bash
# A sharded msd-sweep run as a Slurm job array: each array task evaluates one
# shard of the grid (--shard auto reads SLURM_ARRAY_TASK_ID, _MIN and _COUNT)
# into the dataset directory, and the array's first task chains a status job
# (--dependency=afterany) that checks the dataset and writes DIR/_SUCCESS.
#
#     sbatch --array=0-15 deploy/slurm/sweep.sbatch GRID.toml DIR
#
# Resubmitting the same line after a failure recomputes only the missing
# shards: a complete part of the same grid is skipped with a message. The
# line for only the missing ones is what `msd-sweep status DIR` prints.
#
# Environment (sbatch passes the submitting shell's environment on):
#   MSD_SWEEP         the msd-sweep binary (default: msd-sweep on PATH)
#   MSD_STATUS_JOB=0  do not chain the status job
#
# The time limit below is an example: size it with the arithmetic in the
# README's "Running on a cluster" section. A shard killed at its limit (Slurm
# sends SIGTERM first) leaves no temporary file and is recomputed on resubmit.
#SBATCH --job-name=msd-sweep
#SBATCH --cpus-per-task=2
#SBATCH --time=01:00:00
#SBATCH --output=msd-sweep-%A_%a.out
#SBATCH --open-mode=append
set -euo pipefail

if [ $# -ne 2 ]; then
    echo "usage: sbatch --array=0-(N-1) $0 GRID.toml DIR" >&2
    exit 64
fi
grid="$1"
dir="$2"
sweep="${MSD_SWEEP:-msd-sweep}"

if [ -z "${SLURM_ARRAY_TASK_ID:-}" ]; then
    echo "sweep.sbatch: not an array task; submit with sbatch --array=0-(N-1)" >&2
    exit 64
fi

if [ "${MSD_STATUS_JOB:-1}" != 0 ] && [ "$SLURM_ARRAY_TASK_ID" = "${SLURM_ARRAY_TASK_MIN:-0}" ]; then
    # Once every task has ended, however it ended: the dataset's state, and
    # DIR/_SUCCESS when it is complete. The status job fails (exit 1) when
    # shards are missing and prints the --array= line that resubmits them.
    sbatch --parsable --job-name=msd-sweep-status \
        --dependency="afterany:${SLURM_ARRAY_JOB_ID}" \
        --output="msd-sweep-status-%j.out" \
        --cpus-per-task=1 \
        --wrap="$(printf '%q status %q' "$sweep" "$dir")"
fi

exec "$sweep" "$grid" --shard auto --threads "${SLURM_CPUS_PER_TASK:-1}" -o "$dir"
