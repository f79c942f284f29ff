#!/usr/bin/env bash
# Runs the tests of every module with `unsafe` code (the SIMD kernels of
# imaging and flow: color, box filter, integral, morphology, pyramid,
# resize, warp, sparse LK, the dense-flow kernels) under valgrind memcheck. Each of these tests
# compares the unsafe (AVX2) path with the plain reference, so memcheck
# sees every unsafe load and store run. Fails on any memcheck error.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v valgrind >/dev/null 2>&1; then
  echo "valgrind not installed: unsafe kernels not checked under memcheck"
  exit 0
fi
bin_of() {
  cargo test --release -p "$1" --lib --no-run --message-format=json 2>/dev/null \
    | grep -o '"executable":"[^"]*"' | tail -n 1 | cut -d'"' -f4
}
run() {
  local crate=$1; shift
  local bin
  bin=$(bin_of "$crate")
  [[ -x "$bin" ]] || { echo "no test binary for $crate" >&2; exit 1; }
  echo "memcheck $crate: $*"
  valgrind --quiet --error-exitcode=99 --leak-check=no "$bin" --test-threads=1 -q "$@"
}
run imaging color:: box_filter integral morphology pyramid resize warp simd
run flow sparse::pyr_lk dense::
