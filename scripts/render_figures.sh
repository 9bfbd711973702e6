#!/usr/bin/env bash
# The renderer's figures for docs/benchmarks.md ("Renderer"): the race on a track and its baked
# world, at the sizes of the issue, one configuration at a time, each printed as the
# `probekit render` summary (mean and p95 per pass, CPU and GPU) with its settings.
#
#   scripts/render_figures.sh TRACK.glb WORLD.probes [PROBEKIT] [FRAMES]
#
# e.g. with the demo's outputs: scripts/render_figures.sh demo/track.glb demo/world.probes
# Frames default to 30 (the first is measured twice for its exposure, see race.h).
set -euo pipefail
track=${1:?usage: render_figures.sh TRACK.glb WORLD.probes [PROBEKIT] [FRAMES]}
world=${2:?usage: render_figures.sh TRACK.glb WORLD.probes [PROBEKIT] [FRAMES]}
probekit=${3:-build/release/probekit}
frames=${4:-30}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
run() {
  echo "== $*"
  "$probekit" render "$track" "$world" -o "$out" --frames "$frames" --no-video "$@" | sed -n '2,7p;8,11p'
}
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'); LP_NUM_THREADS=${LP_NUM_THREADS:-default}; $(date -u +%Y-%m-%d)"
run --players 4 --size 1280x720
run --players 1 --size 1280x720
run --players 4 --size 1280x720 --lighting vertex
run --players 4 --size 1280x720 --lighting pixel
run --players 4 --size 1280x720 --static-lighting vertex --lighting vertex
run --players 4 --size 640x360
