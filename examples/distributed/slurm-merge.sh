#!/bin/bash
# The merge step of a distributed bake: joins the parts in $OUT into $OUT/world.probes (byte-
# identical to a single-process bake) and the merged log $OUT/world.bake.json.
#SBATCH --job-name=probekit-merge
#SBATCH --cpus-per-task=1
#SBATCH --mem=8G
#SBATCH --output=%x-%j.log
set -euo pipefail
: "${OUT:?}" "${N:?}"
probekit merge "$OUT"/world.shard-*-of-"$N".part -o "$OUT/world.probes"
