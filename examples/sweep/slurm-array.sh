#!/bin/bash
# A Slurm array job: each task runs one shard of the sweep; wmr reads SLURM_ARRAY_TASK_ID and
# SLURM_ARRAY_TASK_COUNT (and SLURM_ARRAY_TASK_MIN, so --array=1-8 works too) by itself.
# Submit the shards, then the merge once they are all done:
#   jobid=$(sbatch --parsable examples/sweep/slurm-array.sh)
#   sbatch --dependency=afterok:$jobid --wrap "wmr sweep merge sweep-shards/* --out sweep"
#SBATCH --job-name=wmr-sweep
#SBATCH --array=0-7
#SBATCH --cpus-per-task=4
#SBATCH --time=00:10:00
set -euo pipefail
mkdir -p sweep-shards
wmr sweep examples/sweep/lecture-wheels.toml --out "sweep-shards/$SLURM_ARRAY_TASK_ID" --renderer cpu
