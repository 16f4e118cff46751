#!/usr/bin/env bash
# The H x alpha sweep on one machine: the 15 cases of petsc-options/sweep/cases.txt
# one after another on 2 MPI ranks (docs/PERFORMANCE.md: faster than two cases at
# a time on one rank each on this 2-core machine), skipping finished cases and
# continuing interrupted ones (run it again after a stop), with overall progress;
# then results.csv, results.md and the figures (jobs/postprocess.py).
#
#   jobs/sweep_local.sh [output_dir] [extra options for every case...]
#
# Default output_dir: output/sweep. The study's settings: 10 periods per case,
# means over the last 6, snapshots in the last two periods. Add -pressure_fft for
# the exact FFT Poisson solver (same answers to the solver tolerance, about 8x
# faster here at the study's time step; docs/PERFORMANCE.md).
set -uo pipefail
cd "$(dirname "$0")/.."
out=${1:-output/sweep}; shift $(( $# > 0 ? 1 : 0 ))
extra=("$@")
mapfile -t cases < <(grep -v '^#' petsc-options/sweep/cases.txt | grep -v '^$')
mkdir -p "$out"
scripts/build.sh >/dev/null || { echo "sweep: the build failed" >&2; exit 1; }
start=$(date +%s); done_now=0; total=${#cases[@]}
for k in "${!cases[@]}"; do
  c=${cases[$k]}; name=${c%.opts}; dir="$out/$name"
  alpha=$(sed -n 's/^-alpha_deg //p' "petsc-options/sweep/$c")
  T=$(awk -v a="$alpha" 'BEGIN { printf "%.12g", 2 * 3.141592653589793 * a * 3.141592653589793 / 180 * 0.012 / 2 / 0.002 }')
  field_start=$(awk -v T="$T" 'BEGIN { printf "%.12g", 8 * T }')
  if [ -f "$dir/summary.json" ] && grep -q '"status": "completed"' "$dir/summary.json"; then
    echo "[$((k + 1))/$total] $name: done already"; continue
  fi
  t0=$(date +%s)
  echo "[$((k + 1))/$total] $name: running (log $dir.log)"
  jobs/run_case.sh "petsc-options/sweep/$c" "$dir" 2 -periods 10 -run_until_periodic false -run_average_periods 6 \
    -io_field_start "$field_start" -io_checkpoint_minutes 10 -run_monitor_interval 0 "${extra[@]}"
  status=$?
  t1=$(date +%s); done_now=$((done_now + 1))
  left=0; for j in $(seq $((k + 1)) $((total - 1))); do
    n=${cases[$j]%.opts}; [ -f "$out/$n/summary.json" ] && grep -q '"status": "completed"' "$out/$n/summary.json" || left=$((left + 1)); done
  per=$(( (t1 - start) / done_now ))
  echo "    $name: status $status in $((t1 - t0)) s; about $((left * per / 60)) min left for $left case(s)"
  [ "$status" -eq 3 ] && { echo "sweep: stopped by a signal; run again to continue"; exit 3; }
done
/usr/bin/python3 jobs/postprocess.py "$out"
