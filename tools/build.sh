#!/usr/bin/env bash
# Installs what is missing, then builds and runs floorbench.
# Usage: tools/build.sh [demo|test|suite|sanitize]
#   (none)    configure and build the Release tree, build/, tests and benchmarks included
#   demo      build/ without the tests, then the main job: the depth paper's experiments on 60-frame
#             versions of the recipe datasets (render, every detector, scores, figures), about
#             2 min on 2 cores; report in paper_report/
#   test      what CI runs (.ci/run): every test under ASan + UBSan with clang (build-asan/),
#             each fuzz harness for 2 s, the threaded tests under TSan with GCC (build-tsan/, the
#             CLI included): tools/sanitize.sh ci; about 19 min on 2 cores
#   suite     build/ with the tests, then every test in it (the Release suite, 90 s once built)
#   sanitize  every test under ASan + UBSan, every threaded test under TSan, each fuzz harness
#             for a few seconds (tools/sanitize.sh all)
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install-deps.sh
# release TESTS [BENCHMARKS]: build/ (the CLI and its plugins) with or without the tests and the
# benchmarks (ON unless said).
release() {
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DFLOORBENCH_BUILD_TESTS="$1" \
    -DFLOORBENCH_BUILD_BENCHMARKS="${2:-ON}"
  cmake --build build -j "$(nproc)"
}
case "${1:-}" in
  demo) release OFF && build/bin/floorbench experiment paper --frames 60 --out paper_report ;;
  test) bash tools/sanitize.sh ci ;;
  suite)
    release ON
    ctest --test-dir build --output-on-failure -j "$(nproc)"
    ;;
  sanitize) bash tools/sanitize.sh all ;;
  "") release ON ;;
  *) echo "usage: tools/build.sh [demo|test|suite|sanitize]" >&2; exit 2 ;;
esac
