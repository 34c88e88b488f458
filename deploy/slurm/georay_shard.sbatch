#!/bin/bash
# One task of a georay plan per array element: submit with
#   sbatch --array=0-$((N-1)) deploy/slurm/georay_shard.sbatch /shared/job/plan.json
# where N is the plan's task count (`georay plan` prints the exact line). Each element runs
# `georay run-shard PLAN`, which reads its 0-based index from SLURM_ARRAY_TASK_ID (rebased on
# SLURM_ARRAY_TASK_MIN) through the same resolver as `georay render`. Tiles land in
# <plan stem>.tiles/ beside the plan (a shared file system); finished tiles are skipped on rerun,
# so `sbatch --array=<failed ids>` again resumes. Then, once: `georay merge PLAN --out OUT.laz`.
#
# Environment: GEORAY (binary, default `georay` on PATH), GEORAY_BACKEND (auto|cpu|gpu, default
# auto; every tile of a plan must use the same backend for a byte-identical merge).
#SBATCH --job-name=georay-shard
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --output=georay-shard-%A_%a.out
#SBATCH --requeue
set -euo pipefail
if [ $# -ne 1 ]; then
    echo "usage: sbatch --array=0-(N-1) $0 PLAN.json" >&2
    exit 2
fi
: "${SLURM_ARRAY_TASK_ID:?run this through sbatch --array (SLURM_ARRAY_TASK_ID is not set)}"
exec "${GEORAY:-georay}" run-shard "$1" --backend "${GEORAY_BACKEND:-auto}"
