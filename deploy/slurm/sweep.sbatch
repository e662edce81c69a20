#!/usr/bin/env bash
# One shard of a gnprl sweep, as a Slurm array task.
#
# 1. Plan once (on the login node; cheap):
#        gnprl sweep plan --spec sweep.toml --out /scratch/$USER/sweep1
#    It prints the number of runs N (also: gnprl sweep status --dir DIR).
# 2. Submit from a directory that has a logs/ subdirectory (Slurm does not
#    create it, and a task whose --output cannot be opened fails silently):
#        mkdir -p logs
#        # one array task per run:
#        sbatch --array=0-$((N-1)) deploy/slurm/sweep.sbatch /scratch/$USER/sweep1
#        # or fewer shards than runs, e.g. 16 shards, at most 4 at a time:
#        sbatch --array=0-15%4 deploy/slurm/sweep.sbatch /scratch/$USER/sweep1
#        # or everything in one job (no --array: runs --shard 0/1):
#        sbatch --cpus-per-task=16 deploy/slurm/sweep.sbatch /scratch/$USER/sweep1
#    Task K of an array 0-(S-1) runs every run i with i % S == K (gnprl reads
#    SLURM_ARRAY_TASK_ID and the array's size from the environment itself), so
#    any S works; runs already finished are skipped, so resubmitting the same
#    command after a timeout or node failure only redoes what is missing.
# 3. Merge (login node, or `sbatch --dependency=afterany:JOBID --wrap ...`):
#        gnprl sweep status --dir /scratch/$USER/sweep1
#        gnprl sweep merge  --dir /scratch/$USER/sweep1   # non-zero exit if runs are missing
#
# Override anything below on the sbatch command line (e.g. --cpus-per-task=8,
# --time=08:00:00, --partition=..., --account=...). rayon uses
# SLURM_CPUS_PER_TASK threads. Task ID runs shard ID/(MAX+1), MAX being the
# array's highest id: start arrays at 0 (an array 1-16 never runs shard 0, a
# stepped array 0-15:2 skips the odd shards). To retry, submit the id list
# `gnprl sweep status` prints (--array=3,7,...): each id is then the first run
# of its shard, and the shards' other runs are finished and skipped.
# The binary is ${GNPRL:-gnprl}: put it on PATH or
#        GNPRL=/abs/path/to/gnprl sbatch ...   (sbatch exports the environment)
# The sweep directory must be on a filesystem shared by all compute nodes.
#
#SBATCH --job-name=gnprl-sweep
#SBATCH --cpus-per-task=2
#SBATCH --ntasks=1
#SBATCH --nodes=1
#SBATCH --time=02:00:00
#SBATCH --output=logs/%x-%A_%a.out
set -euo pipefail

if [[ $# -lt 1 ]]; then
    echo "usage: sbatch --array=0-K deploy/slurm/sweep.sbatch SWEEP_DIR [extra 'gnprl sweep run' args]" >&2
    exit 2
fi
dir=$1
shift
if [[ ! -d $dir ]]; then
    echo "sweep dir '$dir' not found on $(hostname) (cwd $(pwd)); is it on a shared filesystem?" >&2
    exit 2
fi

# gnprl sizes its thread pool from SLURM_CPUS_PER_TASK itself (over any
# RAYON_NUM_THREADS exported from the login shell).

echo "gnprl-sweep: job ${SLURM_ARRAY_JOB_ID:-${SLURM_JOB_ID:-?}} task ${SLURM_ARRAY_TASK_ID:-?}" \
    "(min ${SLURM_ARRAY_TASK_MIN:-?}, max ${SLURM_ARRAY_TASK_MAX:-?}, count ${SLURM_ARRAY_TASK_COUNT:-?})" \
    "cpus ${SLURM_CPUS_PER_TASK:-?} host $(hostname) dir $dir"
echo "gnprl-sweep: start $(date -u +%Y-%m-%dT%H:%M:%SZ)"

# Submitted without --array (and without an explicit --index/--shard): run
# the whole sweep in this one job.
if [[ -z ${SLURM_ARRAY_TASK_ID:-} && $# -eq 0 ]]; then
    set -- --shard 0/1
fi

# Not exec: keep the shell so the end marker below shows up in the log.
rc=0
"${GNPRL:-gnprl}" sweep run --dir "$dir" "$@" || rc=$?

echo "gnprl-sweep: end $(date -u +%Y-%m-%dT%H:%M:%SZ) exit $rc"
exit "$rc"
