#!/usr/bin/env bash
# Installs what is missing, builds, and runs the test suite (every tier but the long one).
# Pass ctest arguments to select, e.g. scripts/run-tests.sh -L unit
set -euo pipefail
case "${1:-}" in
  -h|--help) echo "usage: $0 [ctest arguments]   (none: every tier but the long one; e.g. -L unit, -R restart, -L long)"; exit 0 ;;
esac
cd "$(dirname "$0")/.."
scripts/setup-debian.sh
scripts/build.sh
source scripts/env.sh
# Without arguments every tier but the long one (ctest -L long runs it).
if [ $# -eq 0 ]; then set -- -LE long; fi
exec ctest --test-dir build --output-on-failure "$@"
