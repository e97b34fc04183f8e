#!/usr/bin/env bash
# Builds and runs fulcrum's main demo, fulcrum-demo (the four-arm system on simulated hardware over
# UDP loopback; docs/system.md): installs missing Debian packages, configures (ccache), builds only the
# demo, runs it. Arguments go to the demo (`scripts/demo.sh --help`); output in out/demo unless --out.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=setup.sh
source "$root/scripts/setup.sh"
fulcrum_setup

demo_target=fulcrum-demo
build_dir="$root/build"
cmake -S "$root" -B "$build_dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER_LAUNCHER=ccache \
      -DFULCRUM_BUILD_EXAMPLES=ON >/dev/null
cmake --build "$build_dir" -j2 --target "$demo_target"
args=("$@")
[[ " ${args[*]-} " == *" --out "* ]] || args+=(--out "$root/out/demo")
exec "$build_dir/examples/$demo_target" "${args[@]}"
