#!/bin/bash
# N shards of one bake as local processes, then the merge and a byte comparison with the single
# bake: the check docs/distributed.md's figures come from. Usage: local-shards.sh SCENE N [bake options...]
set -euo pipefail
SCENE=$1; N=$2; shift 2
mkdir -p single sharded
/usr/bin/time -f "single: %e s" probekit bake "$SCENE" -o single/world.probes "$@" > single/out.txt
for ((i = 0; i < N; i++)); do
  /usr/bin/time -f "shard $i of $N: %e s" probekit bake "$SCENE" -o sharded/world.probes "$@" --shard "$i/$N" \
    > "sharded/out$i.txt" &
done
wait
probekit merge sharded/world.shard-*-of-"$N".part -o sharded/world.probes
cmp single/world.probes sharded/world.probes && echo "world: identical"
for f in single/*.exr; do cmp "$f" "sharded/$(basename "$f")"; done && echo "environment maps: identical"
