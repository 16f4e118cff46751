#!/usr/bin/env bash
# Time-step convergence of hhat (docs/PERFORMANCE.md): the retina case at
# H = 1/12 and 1/6, alpha = 8 and 15 degrees, at the paper's time step (CFL 1e-2,
# dt = 1.7e-4) and larger ones, each run for a fixed number of periods; prints
# the mean of hhat over the periods after the transient and its change against
# the paper's dt.
#
#   jobs/dt_convergence.sh [outdir] [periods] [dts...]
#
# Defaults: output/dt_convergence, 10 periods, dt = 1.7e-4 5e-4 1e-3.
# Runs with the exact FFT Poisson solver (-pressure_fft; the answers equal
# BoomerAMG's to its tolerance), 2 MPI ranks per run, one run after another;
# finished runs are skipped, interrupted ones continued (jobs/run_case.sh).
set -uo pipefail
cd "$(dirname "$0")/.."
source jobs/study_settings.sh
out=${1:-output/dt_convergence}
periods=${2:-10}
shift $(( $# > 2 ? 2 : $# )) || true
dts=("$@")
[ ${#dts[@]} -gt 0 ] || dts=(1.7e-4 5e-4 1e-3)
mkdir -p "$out"
for alpha in 8 15; do
  for H in 0.08333333333333333 0.16666666666666666; do
    for dt in "${dts[@]}"; do
      dir="$out/a${alpha}_H${H:0:6}_dt$dt"
      echo "alpha=$alpha H=$H dt=$dt"
      run_study_case dt_convergence petsc-options/retina_common.opts "$dir" 2 -alpha_deg "$alpha" \
        -buckle_height "$H" -dt "$dt" -periods "$periods" -run_until_periodic false -run_average_periods 8 \
        -pressure_fft -io_initial_fields 0 -io_final_fields 0 -run_monitor_interval 0
    done
  done
done
/usr/bin/python3 - "$out" <<'PY'
import glob, json, os, sys
rows = {}
for f in sorted(glob.glob(os.path.join(sys.argv[1], "*", "summary.json"))):
    s = json.load(open(f))
    p = s["parameters"]["inputs"]
    key = (p["alpha_deg"], round(s["wall"]["buckle_height"], 4))
    rows.setdefault(key, []).append((s["run"]["dt"], s.get("hhat_mean"), s.get("hhat_left_std"), s.get("hhat_right_std"),
                                     s.get("average_periods"), s["status"][:40]))
print("alpha  H       dt        hhat_mean  std_L    std_R    periods  change vs smallest dt")
for key in sorted(rows):
    runs = sorted(rows[key])
    ref = runs[0][1]
    for dt, h, sl, sr, n, st in runs:
        if h is None:
            print("%5g  %.4f  %.2e  (%s)" % (key[0], key[1], dt, st))
            continue
        print("%5g  %.4f  %.2e  %.5f   %.5f  %.5f  %d        %+.2f %%" % (key[0], key[1], dt, h, sl, sr, n, 100 * (h / ref - 1)))
PY
