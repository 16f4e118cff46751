#!/usr/bin/env bash
# The H x alpha sweep on one machine: the 15 cases of petsc-options/sweep/cases.txt
# two at a time on 1 MPI rank each (the default; RF_SWEEP_SLOTS=1 runs one at a
# time on 1 rank, beside other work), or one after another on 2 ranks with
# RF_SWEEP_PAIRS=0 (times: docs/RESULTS.md); skipping finished cases and
# continuing interrupted ones (run it again after a stop), with overall progress;
# then results.csv, results.md and the figures (jobs/postprocess.py). SIGTERM,
# SIGUSR1 or Ctrl-C make the running cases checkpoint and stop (exit status 3).
#
#   jobs/sweep_local.sh [output_dir] [extra options for every case...]
#
# Default output_dir: output/sweep. The study's settings (jobs/study_settings.sh):
# dt = 5.2e-4, 15 periods per case, means over the last 10, snapshots in the last
# two periods. The case files choose the exact FFT Poisson solver (BoomerAMG's
# answers to its tolerance, faster here; docs/PERFORMANCE.md).
set -uo pipefail
case "${1:-}" in -h|--help) sed -n '2,/^set /p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;; esac
cd "$(dirname "$0")/.."
source jobs/study_settings.sh
out=${1:-output/sweep}; shift $(( $# > 0 ? 1 : 0 ))
extra=("$@")
check_output_dir sweep "$out" || exit 1
mapfile -t cases < <(study_cases)
mkdir -p "$out" || { echo "sweep: error: cannot create the output directory '$out'" >&2; exit 1; }
scripts/build.sh >/dev/null || { echo "sweep: the build failed" >&2; exit 1; }
check_case_options sweep "petsc-options/sweep/${cases[0]}" "${extra[@]}" || exit 1
pairs=${RF_SWEEP_PAIRS:-1}
if [ "$pairs" = 1 ]; then
  ranks=1; slots=${RF_SWEEP_SLOTS:-2}
  # Two separate mpirun calls would each bind their rank to the first core.
  export RF_LAUNCHER=${RF_LAUNCHER:-mpirun --bind-to none -n 1}
  # A stop signal reaches the rank through mpirun, which kills it this long
  # after: time for its checkpoint (as jobs/mpirun_stop_safe.sh sets it).
  export OMPI_MCA_odls_base_sigkill_timeout=${OMPI_MCA_odls_base_sigkill_timeout:-10}
else
  ranks=2; slots=1
fi
start=$(date +%s); done_now=0; total=${#cases[@]}; stopped=0; failed=0
# (for the estimate of the time left only; run_case.sh decides what is finished)
is_done() { [ -f "$out/$1/summary.json" ] && grep -q '"status": "completed"' "$out/$1/summary.json"; }
run_one() {  # k: runs case k and reports its status and the time left
  local k=$1 c=${cases[$1]} name=${cases[$1]%.opts} opts t0 status
  mapfile -t opts < <(study_options "$(case_alpha "petsc-options/sweep/$c")")
  t0=$(date +%s)
  echo "[$((k + 1))/$total] $name: running on $ranks rank(s) (log $out/$name.log)"
  jobs/run_case.sh "petsc-options/sweep/$c" "$out/$name" "$ranks" "${opts[@]}" -io_checkpoint_minutes 10 \
    -run_monitor_interval 0 "${extra[@]}" &
  local pid=$!
  # A signal goes on to run_case.sh, which makes the run checkpoint and stop; wait for it.
  trap 'kill -TERM $pid 2>/dev/null' TERM USR1 INT
  wait $pid; status=$?
  while kill -0 $pid 2>/dev/null; do wait $pid; status=$?; done
  echo "    $name: status $status in $(( $(date +%s) - t0 )) s"
  return $status
}
# A signal to this script goes on to the running cases (each checkpoints and stops).
trap 'stopped=1; for p in $(jobs -p); do kill -TERM "$p" 2>/dev/null; done' TERM USR1 INT
reap() {  # waits for one running case; notes a stop by a signal
  local status
  wait -n; status=$?
  [ "$status" -eq 3 ] && stopped=1
  [ "$status" -ne 0 ] && [ "$status" -ne 3 ] && failed=$((failed + 1))
  done_now=$((done_now + 1))
  local left=0 j; for j in "${!cases[@]}"; do is_done "${cases[$j]%.opts}" || left=$((left + 1)); done
  left=$((left - $(jobs -rp | wc -l)))
  [ $left -lt 0 ] && left=0
  echo "    about $(( left * ( $(date +%s) - start ) / done_now / 60 )) min left for $left case(s) not yet started"
}
# The longest cases first (their steps scale with the period, T ~ alpha: a
# 15 deg case takes about 1.8 times an 8 deg one), so that the two slots
# finish at nearly the same time (longest-processing-time order).
mapfile -t order < <(for k in "${!cases[@]}"; do
  echo "$(case_alpha "petsc-options/sweep/${cases[$k]}") $k"
done | sort -s -k1,1gr | awk '{print $2}')
for k in "${order[@]}"; do
  # Every case goes through jobs/run_case.sh, which skips one finished with
  # these settings (saying what ended it) and refuses a directory of other
  # settings (a smoke test's 50 steps are not a finished case).
  while [ "$(jobs -rp | wc -l)" -ge "$slots" ]; do reap; done
  [ "$stopped" = 1 ] && break
  run_one "$k" &
done
while [ "$(jobs -rp | wc -l)" -gt 0 ]; do reap; done
if [ "$stopped" = 1 ]; then echo "sweep: stopped by a signal; run again to continue"; exit 3; fi
/usr/bin/python3 jobs/postprocess.py "$out"
if [ "$failed" -gt 0 ]; then
  echo "sweep: $failed case(s) failed (their status and error above; each log is $out/<case>.log)" >&2
  exit 2
fi
