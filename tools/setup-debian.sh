#!/usr/bin/env bash
# Installs the Debian 12 packages fdcosim needs, skipping those already there.
#   tools/setup-debian.sh          build + run + test dependencies
#   tools/setup-debian.sh --bench  also YADE 2023.02a, the reference DEM code
#                                  the benchmarks are measured against
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libdeal.ii-dev          # FE pipe solver (deal.II 9.4)
  libeigen3-dev           # small dense linear algebra
  libzmq3-dev cppzmq-dev  # the coupling transport
  libhdf5-dev             # every output file, traces, saved states
  zlib1g-dev              # CRC-32 checksums of checkpoint files
  libopenmpi-dev openmpi-bin  # the DEM on several MPI ranks (mpirun)
  libgtest-dev            # the test suite
  libtomlplusplus-dev     # case files (TOML)
  nlohmann-json3-dev      # JSON results (summary.json, fe_summary.json, dem_summary.json)
  python3 python3-numpy python3-matplotlib python3-h5py  # tools/: plots, reports
)
if [[ "${1:-}" == "--bench" ]]; then
  packages+=(yade)        # the DEM reference, run beside ours in bench/
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if (( ${#missing[@]} == 0 )); then
  echo "setup: all ${#packages[@]} Debian packages are installed"
  exit 0
fi

echo "setup: installing ${missing[*]}"
sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
