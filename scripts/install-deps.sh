#!/usr/bin/env bash
# Installs hexshape's build, test and plot dependencies from Debian packages, only those missing.
# Idempotent; needs root (or sudo). Usage: scripts/install-deps.sh [--fuzz]
set -euo pipefail

# Exodus II (libexodusii-dev, on libnetcdf-dev) and gmsh (libgmsh-dev) files; the Python module
# (pybind11-dev, python3-dev for /usr/bin/python3, numpy); the tests check files against meshio
# (python3-meshio, python3-netcdf4 for its Exodus support) and gmsh itself (gmsh). The sliding
# boundary uses CGAL's AABB trees (libcgal-dev); distributed runs METIS and Open MPI.
packages=(cmake g++ make libeigen3-dev libnlopt-cxx-dev libopenmesh-dev nlohmann-json3-dev
          libgtest-dev libgmock-dev libbenchmark-dev python3-matplotlib python3-numpy
          libexodusii-dev libnetcdf-dev libgmsh-dev gmsh pybind11-dev python3-dev python3-meshio
          python3-netcdf4
          libcgal-dev libmetis-dev libopenmpi-dev openmpi-bin)
if [[ "${1:-}" == "--fuzz" ]]; then
  packages+=(clang libclang-rt-14-dev)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all dependencies present"
  exit 0
fi

as_root=()
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "install-deps: need root to install: ${missing[*]}" >&2; exit 1; }
  as_root=(sudo)
fi
echo "install-deps: installing ${missing[*]}"
"${as_root[@]}" apt-get update -qq
DEBIAN_FRONTEND=noninteractive "${as_root[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
