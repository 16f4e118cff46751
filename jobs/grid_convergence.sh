#!/usr/bin/env bash
# Grid convergence of the study's reference case (H = L/12, alpha = 8 deg;
# docs/RESULTS.md, "Convergence"): the paper's grid and the grids refined by
# 1.5 and 2.25 (the flaps' points scaled with them), each 40 periods from rest
# at dt = 5.2e-4 on 1 rank with the FFT solver, two at a time; then hhat of
# periods 5-40 with its standard error and the differences between the grids
# (jobs/period_means.py).
#
#   jobs/grid_convergence.sh [output_dir] [extra options for every run...]
#
# Default output_dir: output/convergence. Finished runs are skipped,
# interrupted ones continued (jobs/run_case.sh). The finest grid takes about
# 3 h on one core of the development machine (the paper's grid 20 min, 1.5x 50 min).
set -uo pipefail
cd "$(dirname "$0")/.."
source jobs/study_settings.sh
out=${1:-output/convergence}; shift $(( $# > 0 ? 1 : 0 ))
extra=("$@")
mkdir -p "$out"
scripts/build.sh >/dev/null || { echo "convergence: the build failed" >&2; exit 1; }
opts=(-dt 5.2e-4 -pressure_fft -periods 40 -run_until_periodic false -run_average_periods 36 -io_field_dt 0
      -io_timeseries_interval 10 -io_checkpoint_minutes 10 -run_monitor_interval 0)
run() { echo "convergence: $1"; run_study_case convergence "petsc-options/$1.opts" "$out/$1" 1 "${opts[@]}" "${extra[@]}"; }
for name in retina_H12_a8_refine2.25 retina_H12_a8_refine1.5 retina_H12_a8; do
  if [ "$name" = retina_H12_a8_refine2.25 ]; then run "$name" & else run "$name"; fi
done
wait
/usr/bin/python3 jobs/period_means.py --first 5 "$out/retina_H12_a8" "$out/retina_H12_a8_refine1.5" \
  "$out/retina_H12_a8_refine2.25"
