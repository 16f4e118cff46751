#!/usr/bin/env bash
# Submits the sweep to SLURM: the array job (jobs/sweep_slurm.sbatch), then a
# dependent job that collects results.csv, results.md and the figures.
#   jobs/submit_sweep.sh [--dry-run] [output_dir] [extra options for every case]
# --dry-run prints the commands instead of running them.
set -euo pipefail
cd "$(dirname "$0")/.."
dry=0
if [ "${1:-}" = "--dry-run" ]; then dry=1; shift; fi
out=${1:-output/sweep}; shift $(( $# > 0 ? 1 : 0 ))
extra="$*"
n=$(grep -v '^#' petsc-options/sweep/cases.txt | grep -cv '^$')
submit=(sbatch --parsable --array=0-$((n - 1)) --export=ALL,RF_SWEEP_OUT="$out",RF_SWEEP_EXTRA="$extra"
        jobs/sweep_slurm.sbatch)
collect=(sbatch --dependency=afterany:JOBID --ntasks=1 --time=00:20:00 --job-name=retinaflaps-collect
         --wrap="/usr/bin/python3 jobs/postprocess.py $out")
if [ $dry -eq 1 ]; then
  echo "would build:  scripts/build.sh"
  echo "would submit: ${submit[*]}"
  echo "would submit: ${collect[*]}   (JOBID: the array job's id)"
  echo "cases ($n):"; grep -v '^#' petsc-options/sweep/cases.txt | grep -v '^$' | sed 's/^/  /'
  exit 0
fi
scripts/build.sh
jobid=$("${submit[@]}")
echo "array job $jobid ($n cases) -> $out"
collect[1]="--dependency=afterany:$jobid"
"${collect[@]}"
