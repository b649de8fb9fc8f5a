#!/usr/bin/env bash
# Hostile input and races (docs/architecture.md, "Fuzzing and sanitizers"):
#   bash tools/sanitize.sh asan                 the whole test suite under ASan + UBSan, with clang
#                                               (build-asan/)
#   bash tools/sanitize.sh tsan                 the tests that use threads under TSan, with GCC
#                                               (build-tsan/, the CLI included)
#   bash tools/sanitize.sh fuzz [NAME|all] [S]  each libFuzzer harness S seconds (default 60) from
#                                               its seeds (build-asan/); tools/fuzz.sh is this
#   bash tools/sanitize.sh ci                   asan, every harness for 2 s with a fixed seed, tsan
#                                               (what tools/build.sh test and so CI run)
#   bash tools/sanitize.sh all                  asan, tsan, then every harness for 4 s (tools/build.sh
#                                               sanitize)
# Exit 1 on a failed test, a sanitizer report, or a fuzzer's crash, leak or timeout (with the
# reproducer's path and how to replay it); 2 on a bad command line.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
if ! command -v clang++ >/dev/null || ! dpkg-query -W libclang-rt-14-dev >/dev/null 2>&1; then
  echo "sanitize.sh: needs clang and libclang-rt-14-dev (bash tools/install-deps.sh installs them)" >&2
  exit 2
fi
jobs=$(nproc)
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export LSAN_OPTIONS="suppressions=$root/tests/sanitizers/lsan.supp:print_suppressions=0"
export TSAN_OPTIONS="suppressions=$root/tests/sanitizers/tsan.supp:halt_on_error=1:second_deadlock_stack=1"

# build-asan/: every library, test and the harness binary with ASan + UBSan and libFuzzer's
# coverage, at -O1 with line tables (reports with file:line); the fuzzers run from the same tree.
# FLOORBENCH_ASAN_BUILD=DIR uses another folder for it.
asan=${FLOORBENCH_ASAN_BUILD:-build-asan}
configure_asan() {
  CC=clang CXX=clang++ cmake -S . -B "$asan" -DCMAKE_BUILD_TYPE=Sanitize \
    -DCMAKE_CXX_FLAGS_SANITIZE="-O1 -gline-tables-only" -DFLOORBENCH_SANITIZE=ON \
    -DFLOORBENCH_FUZZ=ON -DFLOORBENCH_FUZZ_COVERAGE=ON -DFLOORBENCH_NATIVE=OFF \
    -DFLOORBENCH_BUILD_TESTS=ON -DFLOORBENCH_BUILD_BENCHMARKS=OFF >/dev/null
}
run_asan() {
  configure_asan
  cmake --build "$asan" -j"$jobs"
  ctest --test-dir "$asan" --output-on-failure -j"$jobs" --timeout 900
}

# The tests whose code runs threads: TBB tiles of the ray caster and RGB camera, the parallel
# evaluation and sweep loops with their progress bar, the OpenNI2 device's frame thread. Built
# with GCC, the compiler the README's commands build with, so CI compiles every file with it too.
tsan_tests=(sim/raycaster sim/rgb sim/dataset tools/eval_cli tools/sweep_cli hw/openni2)
tsan_build() {
  local targets=(floorbench floorbench_openni2_driver) t
  for t in "${tsan_tests[@]}"; do targets+=("test_${t//\//_}"); done
  # A tree another compiler configured (clang, before): CMake would drop these options with it.
  if [ -f build-tsan/CMakeCache.txt ] &&
    ! grep -q '^CMAKE_CXX_COMPILER:[A-Z]*=.*g++$' build-tsan/CMakeCache.txt; then
    rm -rf build-tsan
  fi
  CC=gcc CXX=g++ cmake -S . -B build-tsan -DCMAKE_BUILD_TYPE=Sanitize \
    -DCMAKE_CXX_FLAGS_SANITIZE="-O1 -g1" -DFLOORBENCH_TSAN=ON -DFLOORBENCH_NATIVE=OFF \
    -DFLOORBENCH_BUILD_BENCHMARKS=OFF >/dev/null
  cmake --build build-tsan -j"$jobs" --target "${targets[@]}"
}
run_tsan() {
  tsan_build
  local regex
  regex="^($(echo "${tsan_tests[@]}" | tr ' ' '|'))\$"
  ctest --test-dir build-tsan --output-on-failure -j"$jobs" --timeout 900 -R "$regex"
}

# CI: the ASan tree and suite, the fuzzers, then the TSan tree and its tests.
run_ci() {
  run_asan
  FLOORBENCH_FUZZ_SEED=1 run_fuzz all 2
  run_tsan
}

# One harness for `seconds`: its corpus starts from its seeds (tests/fuzz/seeds.cc) and the kept
# regressions; prints its executions and coverage, or the reproducer; fails on a finding.
fuzz_one() {
  local t=$1 seconds=$2 build=$3
  local corpus=$build/fuzz/corpus/$t artifacts=$build/fuzz/artifacts/$t
  local log=$build/fuzz/$t.log dict=$build/fuzz/$t.dict status=0
  mkdir -p "$corpus" "$artifacts"
  FLOORBENCH_FUZZ_SEEDS=$corpus "$build/bin/fuzz_$t" >/dev/null
  if [ -d "tests/fuzz/regressions/$t" ]; then cp tests/fuzz/regressions/"$t"/* "$corpus"/; fi
  # The dictionary: common tokens, the keys and names in the seeds, the harness's own extras.
  {
    grep -v '^#' tests/fuzz/dict/common.dict
    grep -ahoE '"[A-Za-z_][A-Za-z0-9_.]{1,40}"' "$corpus"/seed_* | sort -u | sed 's/"/\\"/g; s/.*/"&"/' || true
    local extra=tests/fuzz/dict/${t/#glb/gltf}.dict  # .glb and .gltf share glTF's keys
    if [ -f "$extra" ]; then cat "$extra"; fi
  } >"$dict"
  local flags=("-dict=$dict")
  # FLOORBENCH_FUZZ_SEED fixes the mutations (CI: the same inputs on every run, so a finding
  # is not a matter of luck); unset, each run explores anew.
  if [ -n "${FLOORBENCH_FUZZ_SEED:-}" ]; then flags+=("-seed=$FLOORBENCH_FUZZ_SEED"); fi
  # -timeout and -rss_limit_mb bound each input: a hang or a blow-up is a failure.
  if ! "$build/bin/fuzz_$t" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=2560 \
      -print_final_stats=1 -artifact_prefix="$artifacts/" "${flags[@]}" "$corpus" \
      >"$log" 2>&1; then
    status=1
    echo "fuzz: $t FAILED; reproducer(s) in $artifacts/:"
    ls "$artifacts"
    grep -m1 -E "ERROR: |SUMMARY: |floorbench fuzz: " "$log" || true
    echo "  replay: $build/bin/fuzz_$t $artifacts/<file>   log: $log"
  fi
  local runs cov
  runs=$(grep -oP 'stat::number_of_executed_units: \K[0-9]+' "$log" | tail -1 || true)
  cov=$(grep -oP 'cov: \K[0-9]+' "$log" | tail -1 || true)
  printf 'fuzz: %-16s %9s executions in %s s, coverage %s edges\n' "$t" "${runs:-?}" \
    "$seconds" "${cov:-?}"
  return $status
}

# Every harness, or one, for `seconds` each.
run_fuzz() {
  local target=${1:-all} seconds=${2:-60} build=$asan
  configure_asan
  cmake --build "$build" -j"$jobs" --target fuzzers
  local names=()
  for f in "$build"/bin/fuzz_*; do [ -L "$f" ] && names+=("${f##*/fuzz_}"); done
  if [ "$target" = list ]; then printf '%s\n' "${names[@]}"; return 0; fi
  if [ "$target" != all ]; then
    if [[ ! " ${names[*]} " =~ " $target " ]]; then
      echo "fuzz.sh: no harness $target (have: ${names[*]})" >&2
      return 2
    fi
    names=("$target")
  fi
  # The harnesses write each input as a file: in memory when there is a tmpfs, which is faster.
  if [ -z "${TMPDIR:-}" ] && [ -d /dev/shm ] && [ -w /dev/shm ]; then export TMPDIR=/dev/shm; fi
  # As many harnesses at once as there are cores; each one's report is printed in order.
  local status=0 out=$build/fuzz/reports i pids=()
  mkdir -p "$out"
  for i in "${!names[@]}"; do
    if [ ${#pids[@]} -ge "$jobs" ]; then
      wait "${pids[$((i - jobs))]}" || status=1
    fi
    fuzz_one "${names[$i]}" "$seconds" "$build" >"$out/${names[$i]}" 2>&1 &
    pids+=($!)
  done
  for i in "${!pids[@]}"; do
    if [ "$i" -ge $((${#pids[@]} - jobs)) ]; then wait "${pids[$i]}" || status=1; fi
  done
  for t in "${names[@]}"; do cat "$out/$t"; done
  return $status
}

case "${1:-}" in
  asan) run_asan ;;
  tsan) run_tsan ;;
  fuzz) shift; run_fuzz "$@" ;;
  ci) run_ci ;;
  all) run_asan && run_tsan && run_fuzz all "${FLOORBENCH_FUZZ_SECONDS:-4}" ;;
  *) sed -n 2,15p "$0" >&2; exit 2 ;;
esac
