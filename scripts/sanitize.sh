#!/usr/bin/env bash
# Builds the unit, analytic, property, stress, regression and CLI suites with
# AddressSanitizer + UndefinedBehaviorSanitizer (gcc, whose libasan includes
# LeakSanitizer) in build-asan/ and runs them; any report fails the run.
#
#   bash scripts/sanitize.sh [ctest arguments...]     # e.g. -L unit
#
# .ci/run runs it after the main tests: ~12 min to build on 2 cores and ~1–2 min to run
# (results/stability/README.md, "Sanitizers").
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DIBATM_SANITIZE="address;undefined" \
  -DIBATM_WARNINGS_AS_ERRORS=ON >/dev/null
cmake --build build-asan -j "${IBATM_JOBS:-$(nproc)}"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
cd build-asan
# The numpy reference test runs the binary hundreds of times; the C++ suites cover it.
# The Python-driven suites (the explorer's HTTP and browser tests, the Python module,
# which is not built here, and the Slurm cluster) run in the main build only.
# One montage test passes but LeakSanitizer's own tracer crashes (signal 11) at its exit
# while OpenImageIO's worker threads are alive; ASan and UBSan report nothing there.
ctest -j "${IBATM_JOBS:-$(nproc)}" --output-on-failure --timeout 1800 -LE "reference|browser|explorer|python|slurm" \
  -E "^Montage.DrawnPageMatchesTheLayoutAndKeepsThePanels$" "$@"
