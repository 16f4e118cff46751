#!/usr/bin/env bash
# Installs what is missing, builds, and runs the whole test suite (all tiers).
# Pass ctest arguments to select, e.g. scripts/run-tests.sh -L unit
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup-debian.sh
scripts/build.sh
source scripts/env.sh
exec ctest --test-dir build --output-on-failure "$@"
