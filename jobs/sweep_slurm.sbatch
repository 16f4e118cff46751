#!/usr/bin/env bash
# The H x alpha sweep on a SLURM cluster: one array task per case of
# petsc-options/sweep/cases.txt (15), 2 MPI ranks each. A task near its time
# limit gets SIGUSR1, the application writes a checkpoint and exits with status
# 3, and the task requeues itself; the next start continues from the checkpoint
# (jobs/run_case.sh); finished cases are skipped. Submit with jobs/submit_sweep.sh.
# Resources, from measurement (the development VM, 2026-12-23 and -24, 07f650e,
# ede543c, c9b5fe4 and b8e4803, dt 5.2e-4, 15 periods, FFT): a case takes 1.8-3 min at
# 8 deg, 2.7-4 min at 12, 3.2-4.8 at 15 on 1 rank (two at a time; the least at b8e4803:
# 110-120, 161-165 and 195-208 s), 0.75 times that on 2 ranks (docs/PERFORMANCE.md:
# 5.2-5.3 against 6.9 s per period at 8 deg); peak memory
# 60-84 MB per rank (benchmark.py's RSS). The 2 hours and 1 GB per CPU below leave a cluster's
# slower or shared cores a wide margin; a task stopped at its limit requeues.
#SBATCH --job-name=retinaflaps-sweep
#SBATCH --array=0-14
#SBATCH --ntasks=2
#SBATCH --cpus-per-task=1
#SBATCH --mem-per-cpu=1G
#SBATCH --time=02:00:00
#SBATCH --signal=B:USR1@300
#SBATCH --requeue
#SBATCH --output=sweep-%A_%a.out
#SBATCH --open-mode=append
set -uo pipefail
cd "${SLURM_SUBMIT_DIR:-.}"
OUT=${RF_SWEEP_OUT:-output/sweep}
# The options for every case, one per line (jobs/submit_sweep.sh writes them).
EXTRA=()
if [ -n "${RF_SWEEP_EXTRA_FILE:-}" ]; then mapfile -t EXTRA < "$RF_SWEEP_EXTRA_FILE"; fi
source jobs/study_settings.sh
mapfile -t cases < <(study_cases)
idx=${SLURM_ARRAY_TASK_ID:?run as an array job}
c=${cases[$idx]:?no case $idx}
name=${c%.opts}
mapfile -t opts < <(study_options "$(case_alpha "petsc-options/sweep/$c")")
export RF_LAUNCHER=${RF_LAUNCHER:-srun --mpi=${RF_SRUN_MPI:-pmix}}
echo "task $idx ($c), attempt ${SLURM_RESTART_COUNT:-0}, $(date)"
jobs/run_case.sh "petsc-options/sweep/$c" "$OUT/$name" "${SLURM_NTASKS:-2}" "${opts[@]}" -io_checkpoint_minutes 20 \
  -run_monitor_interval 5000 "${EXTRA[@]}" &
pid=$!
trap 'kill -USR1 $pid' USR1
wait $pid; status=$?
while kill -0 $pid 2>/dev/null; do wait $pid; status=$?; done
if [ "$status" -eq 3 ]; then
  echo "case $name stopped with a checkpoint: requeueing ${SLURM_ARRAY_JOB_ID}_${idx}"
  scontrol requeue "${SLURM_ARRAY_JOB_ID}_${idx}"
fi
exit $status
