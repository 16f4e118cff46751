#!/usr/bin/env bash
# Installs the Debian 12 packages retinaflaps needs, only those missing
# (idempotent: a second run installs nothing and does not touch the network).
set -euo pipefail

packages=(
  g++ make cmake pkg-config git
  petsc-dev            # PETSc 3.18 with hypre, HDF5, MUMPS
  libeigen3-dev
  openmpi-bin libopenmpi-dev
  libhdf5-openmpi-dev
  python3 python3-numpy python3-h5py python3-matplotlib   # tests and post-processing
)

# --readers: also ParaView's Python and Xvfb, for the XDMF reader test
# (ctest -L readers) and jobs/render_fields.py.
if [ "${1:-}" = "--readers" ]; then packages+=(python3-paraview xvfb xauth); fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all required Debian packages are installed"
  exit 0
fi

echo "setup: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null; then SUDO="sudo"; else
    echo "setup: error: not root and no sudo; install as root: apt-get install ${missing[*]}" >&2
    exit 1
  fi
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup: done"
