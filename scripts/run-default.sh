#!/usr/bin/env bash
# Installs what is missing, builds, and runs the default case on 2 MPI ranks.
# Output goes to output/default (overwritten at each run of this script).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup-debian.sh
scripts/build.sh
source scripts/env.sh
exec mpirun -n 2 build/app/retinaflaps -options_file petsc-options/default.opts -output_dir output/default -output_overwrite "$@"
