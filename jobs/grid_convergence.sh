#!/usr/bin/env bash
# Grid and time-step convergence of the study's reference case (H = L/12,
# alpha = 8 deg): the paper's grid, the grids refined by 1.5 and 2.25, and half
# the time step, each with the sweep's settings (10 periods, means over the last
# 6; jobs/sweep_local.sh), one after another on 2 ranks; then the table and
# convergence.png of jobs/postprocess.py --convergence.
#
#   jobs/grid_convergence.sh [output_dir] [extra options for every run...]
#
# Default output_dir: output/convergence. Finished runs are skipped, interrupted
# ones continued. A run of the paper's grid already made by the sweep can be
# linked in as <output_dir>/retina_H12_a8 to save its cost.
set -uo pipefail
cd "$(dirname "$0")/.."
source jobs/study_settings.sh
mapfile -t opts < <(study_options 8)
out=${1:-output/convergence}; shift $(( $# > 0 ? 1 : 0 ))
extra=("$@")
mkdir -p "$out"
scripts/build.sh >/dev/null || { echo "convergence: the build failed" >&2; exit 1; }
for name in retina_H12_a8 retina_H12_a8_refine1.5 retina_H12_a8_refine2.25 retina_H12_a8_dt_half; do
  echo "convergence: $name"
  run_study_case convergence "petsc-options/$name.opts" "$out/$name" 2 "${opts[@]}" -io_field_dt 0 \
    -io_checkpoint_minutes 10 -run_monitor_interval 0 "${extra[@]}"
done
/usr/bin/python3 jobs/postprocess.py "$out" --out "$out/figures" --convergence "$out"
