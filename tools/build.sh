#!/usr/bin/env bash
# Installs what is missing, configures and builds floorbench (Release) into build/.
# Usage: tools/build.sh [demo|test]   demo: then run the main job; test: then run every test.
# The main job: the depth paper's experiments on 60-frame versions of the recipe datasets
# (render, every detector, scores, figures), about a minute on 2 cores; report in paper_report/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j "$(nproc)"
case "${1:-}" in
  demo) build/bin/floorbench experiment paper --frames 60 --out paper_report ;;
  test) ctest --test-dir build --output-on-failure -j "$(nproc)" ;;
  "") ;;
  *) echo "usage: tools/build.sh [demo|test]" >&2; exit 2 ;;
esac
