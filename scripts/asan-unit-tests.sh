#!/usr/bin/env bash
# Builds the asan preset (AddressSanitizer + UBSan, Debug at -O1, into build/asan) and runs its
# unit tests (ctest label "unit": no data, no GPU), as scripts/test.sh and so CI do after the
# main suite:
#   bash scripts/asan-unit-tests.sh
# Everything the build and the tests print goes to build/asan-unit-tests.log, so that the main
# suite's summary stays readable above: when all pass this prints one line; when the build
# fails, its last lines; when tests fail, their output (the sanitizer reports) and ctest's summary.
set -euo pipefail
cd "$(dirname "$0")/.."
log=build/asan-unit-tests.log
mkdir -p build

# ctest's output reduced to the failed tests (each with the first 200 lines of the output
# printed after its result line: a sanitizer report fits) and the summary from "NN% tests passed".
failures_of() {
  awk '/^ *[0-9]+\/[0-9]+ Test +#/ { show = /\*\*\*/ && !/\*\*\*(Skipped|Not Run \(Disabled\))/; n = 0 }
       /^ +Start +[0-9]+: / { show = 0 }
       /% tests passed, / { summary = 1 }
       show && ++n == 201 { print "    [... cut here; the rest is in the log]" }
       summary || (show && n <= 200)' "$1"
}

echo "asan: building the asan preset and running its unit tests (output in $log)"
start=$SECONDS
if ! { cmake --preset asan && cmake --build --preset asan; } >"$log" 2>&1; then
  tail -n 40 "$log"
  echo "asan: the build failed (all of its output is in $log)" >&2
  exit 1
fi
built=$SECONDS
if ! ctest --preset asan -L unit >>"$log" 2>&1; then
  failures_of "$log"
  echo "asan: unit tests failed under AddressSanitizer/UBSan (all of the output is in $log)" >&2
  exit 1
fi
summary=$(grep -E '^[0-9]+% tests passed, ' "$log" | tail -n 1)
echo "asan: $summary (build $((built - start)) s, tests $((SECONDS - built)) s)"
