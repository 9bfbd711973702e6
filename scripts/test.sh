#!/usr/bin/env bash
# The README's second command: install what is missing, build everything with warnings as
# errors, and run the whole test suite (unit tests; data tests read ../shared and skip without it).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
preset=${PROBEKIT_PRESET:-ci}
cmake --preset "$preset"
cmake --build --preset "$preset"
# The fuzz targets (every reader of untrusted bytes), briefly, where clang (libFuzzer) is
# installed: 60 s shared among them; they build their own clang tree in build/fuzz.
# PROBEKIT_FUZZ_SECONDS=0 skips them.
if [ "${PROBEKIT_FUZZ_SECONDS:-60}" != 0 ]; then
  PROBEKIT_CLI="build/$preset/probekit" bash fuzz/run.sh "${PROBEKIT_FUZZ_SECONDS:-60}"
fi
# The test suite last, so its summary closes the output.
ctest --preset "$preset"
