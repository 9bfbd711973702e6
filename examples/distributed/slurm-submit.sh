#!/bin/bash
# Submits an N-shard bake and its merge: slurm-submit.sh SCENE OUT N
# The merge waits for every array task to succeed (afterok on the array job).
set -euo pipefail
SCENE=$1; OUT=$2; N=$3
export SCENE OUT N
JOB=$(sbatch --parsable --array=0-$((N - 1)) --export=ALL slurm-bake.sh)
sbatch --dependency=afterok:"$JOB" --export=ALL slurm-merge.sh
echo "shards: job $JOB (array 0-$((N - 1))), merge after it"
