#!/bin/bash
# One shard of a campaign per Slurm array task (docs/campaigns.md). Submit from the project's root:
#   sbatch --array=0-15 scripts/slurm/campaign-array.sbatch SPEC OUT_ROOT
# then, when the array is done:
#   build/bin/hil merge SPEC OUT_ROOT/shard-* --out OUT_ROOT/merged
# SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT pick the shard; --resume makes a requeued task continue
# where it stopped.
#SBATCH --job-name=hil-campaign
#SBATCH --cpus-per-task=1
#SBATCH --time=00:30:00
set -euo pipefail
if [[ $# -ne 2 ]]; then
  echo "usage: sbatch --array=0-N campaign-array.sbatch SPEC OUT_ROOT" >&2
  exit 2
fi
spec=$1 out_root=$2
cd "${SLURM_SUBMIT_DIR:-.}"
exec build/bin/hil campaign "$spec" -j "${SLURM_CPUS_PER_TASK:-1}" --out "$out_root/shard-$SLURM_ARRAY_TASK_ID" --resume
