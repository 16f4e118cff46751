#!/usr/bin/env bash
# One case on a SLURM cluster, resubmitted until it is done:
#   sbatch jobs/slurm_case.sbatch petsc-options/retina_H12_a8.opts output/H12_a8
# Five minutes before the time limit SLURM sends SIGUSR1; the application writes
# a checkpoint at the end of its step and exits with status 3; the job then
# requeues itself and the next start continues from the checkpoint.
#SBATCH --job-name=retinaflaps
#SBATCH --ntasks=2
#SBATCH --time=02:00:00
#SBATCH --signal=B:USR1@300
#SBATCH --requeue
#SBATCH --output=retinaflaps-%j.out
#SBATCH --open-mode=append
set -uo pipefail
cd "${SLURM_SUBMIT_DIR:-.}"
# srun's MPI plugin: RF_SRUN_MPI (default pmix; "srun --mpi=list" shows a cluster's).
export RF_LAUNCHER="${RF_LAUNCHER:-srun --mpi=${RF_SRUN_MPI:-pmix}}"
echo "attempt ${SLURM_RESTART_COUNT:-0} of job ${SLURM_JOB_ID:-?}, $(date)"
jobs/run_case.sh "$1" "$2" "${SLURM_NTASKS:-2}" "${@:3}" &
pid=$!
trap 'kill -USR1 $pid' USR1
wait $pid; status=$?
while kill -0 $pid 2>/dev/null; do wait $pid; status=$?; done
if [ "$status" -eq 3 ] && [ -n "${SLURM_JOB_ID:-}" ]; then
  echo "stopped with a checkpoint: requeueing job $SLURM_JOB_ID"
  scontrol requeue "$SLURM_JOB_ID"
fi
exit $status
