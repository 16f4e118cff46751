#!/usr/bin/env bash
# Feedback gains against slip (docs/VERIFICATION.md, "The coupled flaps"): the
# retina case at H = 1/12, alpha = 8 deg on the paper's grid, two periods from
# rest for each pair of gains (beta1 on the integrated slip, beta2 on the slip),
# then a table of the second period's slip on the flaps (max over the points at
# each step: median, mean and max over the period; the free ends' median; the
# RMS over the points: median, mean), the wall's slip, the tip-spring excess and
# the period averages.
#
#   jobs/gain_study.sh [outdir] [beta1:beta2 ...] [-- extra options for every run]
#
# Defaults: output/gain_study and the pairs of the documented study. Runs with
# the exact FFT Poisson solver, 2 MPI ranks, one after another (on 2 cores about
# 50 s each at dt = 2.5e-4, the documented table's, given with -- -dt 2.5e-4;
# twice that at the default dt); finished runs are skipped, interrupted ones
# continued.
set -uo pipefail
cd "$(dirname "$0")/.."
source jobs/study_settings.sh
out=${1:-output/gain_study}; shift $(( $# > 0 ? 1 : 0 ))
pairs=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do pairs+=("$1"); shift; done
[ "${1:-}" = "--" ] && shift
extra=("$@")
[ ${#pairs[@]} -gt 0 ] || pairs=(-1e3:-1e4 -1e4:-1e5 -1e5:-1e6 -1e5:-1e4 -1e6:-1e4 -1e6:-3e4 -1e7:-3e4 -3e6:-1e5)
mkdir -p "$out"
for pr in "${pairs[@]}"; do
  b1=${pr%%:*}; b2=${pr##*:}
  [[ "$pr" == *:* && -n "$b1" && -n "$b2" ]] || { echo "gain_study: '$pr' is not beta1:beta2" >&2; exit 1; }
  dir="$out/b1_${b1}_b2_${b2}"
  echo "beta1=$b1 beta2=$b2"
  run_study_case gain_study petsc-options/retina_H12_a8_paper_scheme.opts "$dir" 2 -coupling_beta1 "$b1" -coupling_beta2 "$b2" \
    -periods 2 -run_until_periodic false -pressure_fft -io_field_dt 0 -io_initial_fields 0 -io_final_fields 0 \
    -run_monitor_interval 0 "${extra[@]}"
done
# The table (jobs/slip_stats.py --gains): the second period of every run in $out.
/usr/bin/python3 jobs/slip_stats.py --gains --after-periods 1 "$out"/b1_*
