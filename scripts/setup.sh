#!/usr/bin/env bash
# Installs the Debian packages fulcrum needs, only those that are missing (fast when all are there).
# Sourced by scripts/test.sh and scripts/demo.sh; can be run alone. Needs root (or sudo) to install.
set -euo pipefail

FULCRUM_PACKAGES=(
  cmake g++ ccache pkg-config make   # toolchain
  libeigen3-dev libsuitesparse-dev   # the library's dependencies (Eigen 3.4, CHOLMOD)
  nlohmann-json3-dev                 # JSON files (system configuration, task definitions)
  libsodium-dev                      # net: the teleoperation link's ChaCha20-Poly1305
  libyaml-cpp-dev                    # drivers: stereo endoscope calibration (ROS camera_info YAML)
  libboost-graph-dev                 # oracle: Bellman-Ford for the task planner tests
  libgtest-dev libbenchmark-dev      # tests and benchmarks
  liborocos-kdl-dev libvisp-dev      # oracles: KDL (kinematics), ViSP (visual servoing)
  python3-getfem python3-scipy gmsh  # oracle: GetFEM (finite elements, XFEM), gmsh (unstructured meshes)
  doxygen libjs-mathjax              # API docs (the docs.doxygen test)
  python3-matplotlib                 # figures (scripts/plot_*.py run with /usr/bin/python3)
  pybind11-dev python3-dev python3-numpy python3-pytest  # the Python package (python/) and its tests
)

fulcrum_missing_packages() {
  local p
  for p in "${FULCRUM_PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || echo "$p"
  done
}

fulcrum_setup() {
  local missing
  missing=$(fulcrum_missing_packages | tr '\n' ' ')
  [ -z "${missing// /}" ] && return 0
  echo "fulcrum: installing missing Debian packages: $missing"
  local sudo=""
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || { echo "fulcrum: need root or sudo to install: $missing" >&2; return 1; }
    sudo="sudo"
  fi
  # A fresh machine has no package lists yet: update before the first install.
  $sudo apt-get update -qq
  # shellcheck disable=SC2086
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends $missing
}

if [ "${BASH_SOURCE[0]}" = "$0" ]; then
  fulcrum_setup
fi
