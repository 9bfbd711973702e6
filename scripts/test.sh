#!/usr/bin/env bash
# The README's second command: install what is missing, build everything with warnings as
# errors, and run the whole test suite (unit tests; data tests read ../shared and skip without it),
# then the unit tests again under AddressSanitizer and UBSan.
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
# The test suite, so its summary closes the output but for the one line of the next step.
ctest --preset "$preset"
# The unit tests again, built with AddressSanitizer and UBSan (the asan preset, its own tree in
# build/asan; its output goes to build/asan-unit-tests.log and only failures are printed).
# PROBEKIT_ASAN_TESTS=0 skips it; so does PROBEKIT_PRESET=asan, whose whole suite just ran.
if [ "${PROBEKIT_ASAN_TESTS:-1}" != 0 ] && [ "$preset" != asan ]; then
  bash scripts/asan-unit-tests.sh
fi
