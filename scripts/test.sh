#!/usr/bin/env bash
# Builds and runs fulcrum's whole test suite: installs missing Debian packages, configures
# (RelWithDebInfo, ccache), builds with -j2, runs CTest. Incremental when re-run.
#
#   scripts/test.sh              the suite, in build/
#   scripts/test.sh --sanitize   the suite built with -fsanitize=address,undefined, in build-asan/
# Extra arguments after `--` go to ctest (e.g. `scripts/test.sh -- -R core`).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=setup.sh
source "$root/scripts/setup.sh"
fulcrum_setup

build_dir="$root/build"
# ccache: paths under the checkout are hashed relative to it and the working directory is left out of
# the hash, so a fresh clone elsewhere (CI) reuses the cache of an earlier build.
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$root}"
export CCACHE_NOHASHDIR="${CCACHE_NOHASHDIR:-true}"
cmake_args=(-DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER_LAUNCHER=ccache
            -DFULCRUM_BUILD_TESTS=ON -DFULCRUM_BUILD_EXAMPLES=ON -DFULCRUM_BUILD_BENCHMARKS=ON)
ctest_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --sanitize)
      build_dir="$root/build-asan"
      cmake_args+=("-DCMAKE_CXX_FLAGS=-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
                   -DFULCRUM_BUILD_BENCHMARKS=OFF -DFULCRUM_SKIP_CONSUMER_TESTS=ON)
      export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}"
      export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
      ;;
    --) shift; ctest_args+=("$@"); break ;;
    *) echo "usage: scripts/test.sh [--sanitize] [-- ctest-args...]" >&2; exit 2 ;;
  esac
  shift
done
# In CI, warnings in the project's own tests, examples and benchmarks are errors.
[ "${CI:-}" = "true" ] && cmake_args+=(-DFULCRUM_WARNINGS_AS_ERRORS=ON)

cmake -S "$root" -B "$build_dir" "${cmake_args[@]}" >/dev/null
cmake --build "$build_dir" -j2
cd "$build_dir"
ctest -j2 --output-on-failure --timeout 900 "${ctest_args[@]}"
