#!/usr/bin/env bash
# Installs every Debian 12 package that building, running and testing dgrl need, and makes sure
# OpenBLAS (not the reference BLAS, ~20x slower) backs libtorch. Idempotent: packages already
# present are not reinstalled, and apt-get update runs only when something is missing.
#   scripts/install-deps.sh          build + run + test
#   scripts/install-deps.sh --bench  also python3-torch, for the Python baseline in bench/
#   scripts/install-deps.sh --fuzz   also clang and its libFuzzer runtime, for scripts/fuzz.sh
set -euo pipefail

pkgs=(
  build-essential cmake pkg-config git
  libeigen3-dev nlohmann-json3-dev libyaml-cpp-dev libcli11-dev
  libgtest-dev libbenchmark-dev
  libmujoco-dev libqhull-dev
  libtorch-dev libopenblas0-pthread libopenblas-dev
  libompl-dev libboost-serialization-dev libboost-filesystem-dev libboost-system-dev
  libfcl-dev libccd-dev liboctomap-dev
  libpng-dev libegl-dev libgl-dev libopengl-dev libgl1-mesa-dri libegl-mesa0 libosmesa6-dev
  graphviz librsvg2-bin ffmpeg chromium
  python3-dev pybind11-dev python3-numpy
  slurmctld slurmd slurm-client munge  # a one-node cluster for the Slurm sweep tests (scripts/slurm-local.sh)
)
for opt in "$@"; do
  case "$opt" in
    --bench) pkgs+=(python3-torch) ;;
    --fuzz) pkgs+=(clang libclang-rt-14-dev) ;;
    *) echo "install-deps: unknown option '$opt' (valid: --bench, --fuzz)" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi

if ((${#missing[@]})); then
  echo "install-deps: installing ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
else
  echo "install-deps: all packages present"
fi

# libtorch links libblas.so.3 / liblapack.so.3 through Debian's alternatives; point them at
# OpenBLAS (pthread flavour) whatever else is installed.
arch=$(dpkg-architecture -qDEB_HOST_MULTIARCH 2>/dev/null || echo x86_64-linux-gnu)
for lib in blas lapack; do
  target=/usr/lib/$arch/openblas-pthread/lib$lib.so.3
  if [[ -e $target ]]; then
    $SUDO update-alternatives --set lib$lib.so.3-$arch "$target" >/dev/null
  fi
done
echo "install-deps: BLAS -> $(readlink -f /usr/lib/$arch/libblas.so.3)"
