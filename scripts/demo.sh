#!/usr/bin/env bash
# The README's first command: install what is missing, build the release preset, and run the
# main job, `probekit demo`: generate the 3 km race track with its probe volumes, bake it, capture
# its environment maps, verify the world against path tracing, render previews of probe-lit cars
# and write an HTML report (docs/demo.md). Extra arguments go to `probekit demo` (e.g. --length 8000).
# Safe to run again: setup installs nothing twice and the build is incremental.
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/setup.sh
cmake --preset release
cmake --build --preset release --target probekit   # the program only: the tests build with scripts/test.sh

out=out/demo
build/release/probekit demo --out "$out" "$@"
echo
echo "demo: open $(pwd)/$out/index.html"
