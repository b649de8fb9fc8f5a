#!/usr/bin/env bash
# Installs what is missing, then builds and runs floorbench.
# Usage: tools/build.sh [demo|test|sanitize]
#   (none)    configure and build the Release tree, build/
#   demo      build/, then the main job: the depth paper's experiments on 60-frame versions of the
#             recipe datasets (render, every detector, scores, figures), about 2 min on 2 cores;
#             report in paper_report/
#   test      build/, then every test in it, then the threaded tests that need no CLI under
#             ThreadSanitizer (tools/sanitize.sh ci); what CI runs (.ci/run), 11 min on 2 cores
#   sanitize  every test under ASan + UBSan (build-asan/), the threaded tests under TSan
#             (build-tsan/), each fuzz harness for a few seconds (tools/sanitize.sh all; 35 min
#             on 2 cores, beyond CI's 20)
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install-deps.sh
release() {
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
  cmake --build build -j "$(nproc)"
}
case "${1:-}" in
  demo) release && build/bin/floorbench experiment paper --frames 60 --out paper_report ;;
  test)
    release
    ctest --test-dir build --output-on-failure -j "$(nproc)"
    bash tools/sanitize.sh ci
    ;;
  sanitize) bash tools/sanitize.sh all ;;
  "") release ;;
  *) echo "usage: tools/build.sh [demo|test|sanitize]" >&2; exit 2 ;;
esac
