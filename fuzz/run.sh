#!/usr/bin/env bash
# Builds the libFuzzer targets with clang and runs each for a share of the given time (default
# 60 s in all):
#   bash fuzz/run.sh [seconds]
# Targets (fuzz/*_fuzz.cpp): the .probes reader, OpenEXR, Radiance HDR, PNG/JPEG textures,
# glTF import, shard parts, and the JSON readers (world, volume sidecar, light rig, bake log).
# Seeds are made at run time: each target writes its own from the library's writers and a few
# hand-made inputs (PROBEKIT_FUZZ_SEEDS), plus examples/sunny_sky.exr and, for the .probes
# reader, the hand-made worlds in examples/worlds converted with an already built probekit
# program when one is found (build/<preset>/probekit), each in every probe encoding.
# What a run finds is kept in $dir/corpora/<target> and used again by the next run; logs are in
# $dir/logs. Exits non-zero when a target crashes, naming the reproducer in $dir/artifacts and
# the command that replays it (dir: PROBEKIT_FUZZ_BUILD_DIR, default build/fuzz).
# PROBEKIT_FUZZ_TARGETS (space separated) runs only those targets.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
dir=${PROBEKIT_FUZZ_BUILD_DIR:-build/fuzz}
all_targets="probes_reader_fuzz exr_reader_fuzz hdr_reader_fuzz image_decode_fuzz gltf_import_fuzz shard_part_fuzz json_readers_fuzz"
read -r -a targets <<< "${PROBEKIT_FUZZ_TARGETS:-$all_targets}"
# Portable kernels only (PROBEKIT_SIMD=OFF): clang 14 lacks __builtin_cpu_supports("f16c"), and
# the readers under test have no SIMD path. The renderer, tests and benchmarks are not built.
cxx=$(command -v clang++-14 || command -v clang++ || true)
if [ -z "$cxx" ]; then
  echo "fuzz/run.sh: clang is not installed; skipping the fuzzers" >&2
  exit 0
fi
cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER="$cxx" \
  -DPROBEKIT_BUILD_FUZZ=ON -DPROBEKIT_BUILD_TOOLS=ON -DPROBEKIT_BUILD_RENDER=OFF -DPROBEKIT_BUILD_TESTS=OFF \
  -DPROBEKIT_BUILD_BENCH=OFF -DPROBEKIT_SIMD=OFF >/dev/null
cmake --build "$dir" --target "${targets[@]}"

share=$(( seconds / ${#targets[@]} ))
[ "$share" -ge 1 ] || share=1
mkdir -p "$dir/artifacts" "$dir/logs"

seed_probes() {  # $1: seed folder
  local cli=${PROBEKIT_CLI:-} candidate
  for candidate in $cli build/${PROBEKIT_PRESET:-ci}/probekit build/ci/probekit build/release/probekit; do
    if [ -x "$candidate" ]; then cli=$candidate; break; fi
  done
  if [ -z "$cli" ]; then
    echo "fuzz/run.sh: no probekit program built; probes_reader_fuzz starts from its own seeds only" >&2
    return
  fi
  for world in examples/worlds/*.json; do
    name=$(basename "$world" .json)
    for enc in float32 half compact32; do
      "$cli" convert "$world" "$dir/$name.$enc.probes" --encoding "$enc" >/dev/null
      # The fuzzer's first byte selects CRC checking: one seed of each kind.
      { printf '\001'; cat "$dir/$name.$enc.probes"; } > "$1/$name.$enc.crc"
      { printf '\000'; cat "$dir/$name.$enc.probes"; } > "$1/$name.$enc.nocrc"
    done
  done
}

failed=()
printf '%-20s %10s %8s %8s %8s\n' target executions cov ft corpus
for t in "${targets[@]}"; do
  bin=$dir/fuzz/$t
  seeds=$dir/seeds/$t
  corpus=$dir/corpora/$t
  rm -rf "$seeds"
  mkdir -p "$seeds" "$corpus"
  max_len=65536
  case $t in
    probes_reader_fuzz) PROBEKIT_FUZZ_SEEDS=$seeds "$bin"; seed_probes "$seeds" ;;
    exr_reader_fuzz) PROBEKIT_FUZZ_SEEDS=$seeds "$bin"; cp examples/sunny_sky.exr "$seeds/" ;;
    gltf_import_fuzz | json_readers_fuzz) PROBEKIT_FUZZ_SEEDS=$seeds "$bin"; max_len=16384 ;;
    *) PROBEKIT_FUZZ_SEEDS=$seeds "$bin" ;;
  esac
  log=$dir/logs/$t.log
  status=0
  "$bin" -max_total_time="$share" -max_len="$max_len" -timeout=30 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$dir/artifacts/$t-" "$corpus" "$seeds" > "$log" 2>&1 || status=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  last=$(grep -E '^#[0-9]+.*cov: ' "$log" | tail -n 1 || true)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<< "$last")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<< "$last")
  printf '%-20s %10s %8s %8s %8s\n' "$t" "${execs:--}" "${cov:--}" "${ft:--}" "$(ls "$corpus" | wc -l)"
  if [ "$status" != 0 ]; then
    failed+=("$t")
    tail -n 40 "$log" >&2
    reproducer=$(sed -n 's/.*Test unit written to \(.*\)$/\1/p' "$log" | tail -n 1)
    echo "fuzz/run.sh: $t failed (exit $status); reproducer: ${reproducer:-none written}; log: $log" >&2
    [ -z "$reproducer" ] || echo "  replay: $bin $reproducer" >&2
  fi
done
if [ "${#failed[@]}" != 0 ]; then
  echo "fuzz/run.sh: crashes in: ${failed[*]}" >&2
  exit 1
fi
