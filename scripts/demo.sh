#!/usr/bin/env bash
# Builds and runs fulcrum's main demo: installs missing Debian packages, configures (ccache),
# builds only the demo, runs it. Arguments go to the demo (`scripts/demo.sh --help`).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=setup.sh
source "$root/scripts/setup.sh"
fulcrum_setup

# The most complete example there is, until the four-arm system demo exists.
demo_target=fulcrum-core-tour
build_dir="$root/build"
cmake -S "$root" -B "$build_dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER_LAUNCHER=ccache \
      -DFULCRUM_BUILD_EXAMPLES=ON >/dev/null
cmake --build "$build_dir" -j2 --target "$demo_target"
exec "$build_dir/examples/$demo_target" "$@"
