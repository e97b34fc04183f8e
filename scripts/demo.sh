#!/usr/bin/env bash
# Builds and runs fulcrum's main demo: installs missing Debian packages, configures (ccache),
# builds only the demo, runs it. Arguments go to the demo (`scripts/demo.sh --help`).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=setup.sh
source "$root/scripts/setup.sh"
fulcrum_setup

# The most complete example there is, until the four-arm system demo exists: the gantry through its
# trocars at 1 kHz. Output (CSV and a PNG figure) goes to out/gantry unless --out is given.
demo_target=fulcrum-gantry
build_dir="$root/build"
cmake -S "$root" -B "$build_dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER_LAUNCHER=ccache \
      -DFULCRUM_BUILD_EXAMPLES=ON >/dev/null
cmake --build "$build_dir" -j2 --target "$demo_target"
out_dir="$root/out/gantry"
args=("$@")
for ((i = 0; i < ${#args[@]}; ++i)); do
  [ "${args[$i]}" = "--out" ] && out_dir="${args[$((i + 1))]:-$out_dir}"
  [ "${args[$i]}" = "--help" ] && exec "$build_dir/examples/$demo_target" --help
done
[[ " ${args[*]} " == *" --out "* ]] || args+=(--out "$out_dir")
"$build_dir/examples/$demo_target" "${args[@]}"
/usr/bin/python3 "$root/scripts/plot_kinematics.py" "$out_dir" "$out_dir/gantry.png"
