#!/usr/bin/env bash
# Installs what is missing, configures and builds floorbench (Release) into build/.
# Usage: tools/build.sh [demo|test]   demo: then run the main job; test: then run every test.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j "$(nproc)"
case "${1:-}" in
  demo) build/bin/floorbench demo --out demo_out ;;
  test) ctest --test-dir build --output-on-failure -j "$(nproc)" ;;
  "") ;;
  *) echo "usage: tools/build.sh [demo|test]" >&2; exit 2 ;;
esac
