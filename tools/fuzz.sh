#!/usr/bin/env bash
# Builds the libFuzzer harnesses of tests/fuzz (clang, ASan + UBSan) and runs one or all of them
# for SECONDS each from their seeds: bash tools/fuzz.sh [NAME|all|list] [SECONDS]. Exit 1 on a
# crash, leak or timeout, printing the reproducer. The same as tools/sanitize.sh fuzz.
exec bash "$(dirname "$0")/sanitize.sh" fuzz "$@"
