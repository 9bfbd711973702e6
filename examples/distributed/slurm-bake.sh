#!/bin/bash
# One shard of a distributed probekit bake, as a Slurm job array task (SLURM_ARRAY_TASK_ID is the
# shard index I, the array size is N). slurm-submit.sh submits the array and the merge after it.
# Inputs and outputs live on a filesystem every node mounts (NFS, Lustre, CephFS): the scene,
# the optional --volumes sidecar and sky image are read by every shard; each shard writes its part
# (<stem>.shard-I-of-N.part), its log and the environment maps of its volumes into $OUT, where
# the merged world goes too (the world names the maps relative to its own folder).
#
# Rerunning a failed shard alone: sbatch --array=<I> --export=ALL,SCENE=...,OUT=...,N=<N>
# slurm-bake.sh (same settings), then the merge: sbatch --dependency=afterok:<that job> slurm-merge.sh.
#SBATCH --job-name=probekit-bake
#SBATCH --array=0-7
#SBATCH --cpus-per-task=16
#SBATCH --mem=16G
#SBATCH --time=02:00:00
#SBATCH --output=%x-%A-%a.log
set -euo pipefail

: "${SCENE:?set SCENE to the .glb/.gltf on the shared filesystem}"
: "${OUT:?set OUT to the output folder on the shared filesystem}"
# N must equal the array size: 0-7 is 8 shards. Every shard and the merge must use the same
# settings: keep them in one place.
N=${N:-${SLURM_ARRAY_TASK_COUNT:?set N, the shard count}}
I=${SLURM_ARRAY_TASK_ID:?run as a Slurm array task}
SETTINGS=(--seed 1 --threads "${SLURM_CPUS_PER_TASK:-0}" --progress lines)

mkdir -p "$OUT"
probekit bake "$SCENE" -o "$OUT/world.probes" "${SETTINGS[@]}" --shard "$I/$N"

