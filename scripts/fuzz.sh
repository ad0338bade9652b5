#!/usr/bin/env bash
# Builds the libFuzzer targets with clang in build-fuzz/ (ASan + UBSan + coverage) and
# runs each for a bounded time, one after another, in a single process each.
#
#   bash scripts/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]     # default 300 s; raw nrrd config
#
# Corpora grow in build-fuzz/corpus/<target>/ (seeded from tests/fuzz/corpus/config/ and,
# for raw and nrrd, from inputs built in code: tests/fuzz/seeds.h).
# Every crash, timeout, leak or OOM input is copied to tests/regression/fuzz/<target>/,
# where ibatm_regression_tests (FuzzReplay.*) replays it in the normal suite: fix the
# finding, keep the input. A summary line per target (runs, seconds, findings) is
# appended to build-fuzz/fuzz_summary.txt.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-300}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(raw nrrd config)

cxx=$(command -v clang++ || command -v clang++-14 || true)
[ -n "$cxx" ] || { echo "fuzz: clang++ not found (Debian: apt-get install clang)" >&2; exit 1; }
if [ ! -f build-fuzz/CMakeCache.txt ]; then
  cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER="$cxx" \
    -DIBATM_BUILD_FUZZERS=ON -DIBATM_BUILD_TESTS=OFF >/dev/null
fi
cmake --build build-fuzz -j "${IBATM_JOBS:-2}" --target "${targets[@]/#/ibatm_fuzz_}" ibatm_fuzz_write_seeds

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
status=0
for t in "${targets[@]}"; do
  corpus=build-fuzz/corpus/$t
  artifacts=build-fuzz/artifacts/$t
  keep=tests/regression/fuzz/$t
  rm -rf "$artifacts"  # earlier findings are already kept in $keep
  mkdir -p "$corpus" "$artifacts" "$keep"
  # Seeds: the config target's YAML files; the volume targets' inputs built in code.
  cp -n tests/fuzz/corpus/"$t"/* "$corpus"/ 2>/dev/null || true
  build-fuzz/tests/fuzz/ibatm_fuzz_write_seeds "$t" "$corpus"
  log=build-fuzz/fuzz_$t.log
  echo "fuzz: $t for ${seconds}s (log $log)"
  # -timeout: one input may take at most 10 s; -rss_limit_mb: an input that needs more
  # memory than this is a finding (a header that asks for gigabytes must be refused).
  set +e
  build-fuzz/tests/fuzz/ibatm_fuzz_$t "$corpus" -max_total_time="$seconds" -timeout=10 \
    -rss_limit_mb=2048 -max_len=4096 -print_final_stats=1 -artifact_prefix="$artifacts/" >"$log" 2>&1
  rc=$?
  set -e
  found=0
  for f in "$artifacts"/*; do
    [ -e "$f" ] || continue
    cp "$f" "$keep"/ && found=$((found + 1))
  done
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  line="$(date -u +%FT%TZ) $t seconds=$seconds runs=$runs exit=$rc findings_kept=$found"
  echo "fuzz: $line"
  echo "$line" >>build-fuzz/fuzz_summary.txt
  [ "$rc" -eq 0 ] || status=1
done
exit $status
