#!/usr/bin/env bash
# The fuzzing stage (issue 23): builds every public header with clang (the self-containment TUs) and
# the libFuzzer binary with ASan + UBSan made fatal and libstdc++ assertions on, then runs every
# target for N seconds from its checked-in corpus (tests/fuzz/corpus/<target>/) with a 5 s per-input
# timeout and a 2 GB memory limit. Any crash, escape, timeout or OOM fails the stage; the input is
# kept under build-fuzz/artifacts/. Installs clang and compiler-rt from Debian when missing.
#   scripts/fuzz.sh [--seconds N] [--target NAME] [--merge]
#     --seconds N   per target (default 30)
#     --target NAME only this target (see tests/fuzz/targets.hpp)
#     --merge       add the inputs that found new coverage to the checked-in corpus
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
seconds=30
only=""
merge=0
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds="$2"; shift 2 ;;
    --target) only="$2"; shift 2 ;;
    --merge) merge=1; shift ;;
    *) echo "usage: $0 [--seconds N] [--target NAME] [--merge]" >&2; exit 2 ;;
  esac
done

# shellcheck source=scripts/setup.sh
source scripts/setup.sh
FULCRUM_PACKAGES+=(clang-14 libclang-rt-14-dev)
fulcrum_setup

export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=true
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_BUILD_TYPE= -DCMAKE_CXX_FLAGS="-O1 -g" \
  -DFULCRUM_BUILD_FUZZERS=ON -DFULCRUM_BUILD_BENCHMARKS=OFF -DFULCRUM_BUILD_EXAMPLES=OFF \
  -DFULCRUM_SKIP_CONSUMER_TESTS=ON -DFULCRUM_BUILD_PYTHON=OFF -DFULCRUM_WARNINGS_AS_ERRORS="${CI:+ON}" "${launcher[@]}" >/dev/null
# Every public header compiles alone under clang (with the project's warnings), and the fuzzer.
cmake --build build-fuzz -j2 --target fulcrum_header_check fulcrum_fuzz

targets=$(sed -n 's/^ *{"\([a-z_]*\)", [a-zA-Z]*},$/\1/p' tests/fuzz/targets.hpp)
mkdir -p build-fuzz/artifacts
failed=()
for t in $targets; do
  [ -n "$only" ] && [ "$t" != "$only" ] && continue
  work="build-fuzz/corpus/$t"
  mkdir -p "$work"
  echo "--- fuzz $t: ${seconds} s"
  if ! FULCRUM_FUZZ_TARGET="$t" build-fuzz/tests/fuzz/fulcrum_fuzz "$work" "tests/fuzz/corpus/$t" \
      -max_total_time="$seconds" -timeout=5 -rss_limit_mb=2048 -max_len=16384 \
      -artifact_prefix="build-fuzz/artifacts/$t-" -print_final_stats=1 2> "build-fuzz/$t.log"; then
    failed+=("$t")
    tail -40 "build-fuzz/$t.log"
  fi
  grep -E "^stat::number_of_executed_units|^#[0-9]+ *DONE" "build-fuzz/$t.log" | tr '\n' ' '
  echo
  if [ "$merge" = 1 ]; then
    FULCRUM_FUZZ_TARGET="$t" build-fuzz/tests/fuzz/fulcrum_fuzz -merge=1 "tests/fuzz/corpus/$t" "$work" \
      -max_len=16384 2>/dev/null
  fi
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: FAILED targets: ${failed[*]} (inputs in build-fuzz/artifacts/)" >&2
  exit 1
fi
echo "fuzz: every target clean"
