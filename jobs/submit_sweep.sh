#!/usr/bin/env bash
# Submits the sweep to SLURM: the array job (jobs/sweep_slurm.sbatch), then a
# dependent job that collects results.csv, results.md and the figures.
#   jobs/submit_sweep.sh [--dry-run] [output_dir] [extra options for every case...]
# The extra options are written one per line to <output_dir>/sweep_extra.args,
# which the array tasks read (so commas, spaces and quotes arrive intact; they
# are not passed through sbatch --export). Each task's log is appended, attempt
# after attempt (requeues), to <output_dir>/logs/sweep-<job>_<task>.out.
# srun's MPI plugin: $RF_SRUN_MPI (default pmix, which Debian's Open MPI and
# SLURM share; "srun --mpi=list" shows a cluster's), or the whole launcher in
# $RF_LAUNCHER.
# --dry-run prints what would be submitted and run, quoted, and writes nothing.
set -euo pipefail
cd "$(dirname "$0")/.."
dry=0
if [ "${1:-}" = "--dry-run" ]; then dry=1; shift; fi
out=${1:-output/sweep}; shift $(( $# > 0 ? 1 : 0 ))
extra=("$@")
for x in "${extra[@]}"; do
  [ "$x" != "--dry-run" ] || { echo "submit_sweep: error: --dry-run must come first: $0 --dry-run [output_dir] [options...]" >&2; exit 1; }
done
source jobs/study_settings.sh
check_output_dir submit_sweep "$out" || exit 1
if [ $dry -eq 0 ] && ! command -v sbatch >/dev/null; then
  echo "submit_sweep: error: sbatch not found: no SLURM on this machine (jobs/sweep_local.sh runs the sweep here; --dry-run shows what would be submitted)" >&2
  exit 1
fi
n=$(study_cases | wc -l)
export RF_SWEEP_OUT="$out" RF_SWEEP_EXTRA_FILE="$out/sweep_extra.args" RF_SRUN_MPI="${RF_SRUN_MPI:-pmix}"
# RF_SWEEP_TASKS: a subset of the array's indices (e.g. "0-2" or "3,7"), default all.
submit=(sbatch --parsable --array="${RF_SWEEP_TASKS:-0-$((n - 1))}" --open-mode=append --output="$out/logs/sweep-%A_%a.out"
        jobs/sweep_slurm.sbatch)
collect=(sbatch --dependency=afterany:JOBID --ntasks=1 --time=00:20:00 --job-name=retinaflaps-collect
         --open-mode=append --output="$out/logs/collect-%j.out" --wrap="/usr/bin/python3 jobs/postprocess.py $(printf '%q' "$out")")
if [ $dry -eq 1 ]; then
  echo "would build:  scripts/build.sh"
  echo "would write:  $out/sweep_extra.args, one option per line:"
  for x in "${extra[@]}"; do printf '  %q\n' "$x"; done
  echo "would submit: $(printf '%q ' "${submit[@]}")"
  echo "  with RF_SWEEP_OUT=$(printf '%q' "$out") RF_SWEEP_EXTRA_FILE=$(printf '%q' "$RF_SWEEP_EXTRA_FILE") RF_SRUN_MPI=$RF_SRUN_MPI"
  echo "would submit: $(printf '%q ' "${collect[@]}")  (JOBID: the array job's id)"
  echo "cases ($n), each task running:"
  while read -r c; do
    mapfile -t opts < <(study_options "$(case_alpha "petsc-options/sweep/$c")")
    printf '  %s: %s\n' "$c" "$(printf '%q ' jobs/run_case.sh "petsc-options/sweep/$c" "$out/${c%.opts}" 2 \
      "${opts[@]}" -io_checkpoint_minutes 20 -run_monitor_interval 5000 "${extra[@]}")"
  done < <(study_cases)
  exit 0
fi
scripts/build.sh
check_case_options submit_sweep "petsc-options/sweep/$(study_cases | head -n 1)" "${extra[@]}" || exit 1
mkdir -p "$out/logs"
printf '%s\n' "${extra[@]}" > "$RF_SWEEP_EXTRA_FILE"
[ ${#extra[@]} -gt 0 ] || : > "$RF_SWEEP_EXTRA_FILE"
jobid=$("${submit[@]}")
echo "array job $jobid (tasks ${RF_SWEEP_TASKS:-0-$((n - 1))} of the $n cases) -> $out (logs in $out/logs)"
collect[1]="--dependency=afterany:$jobid"
"${collect[@]}"
