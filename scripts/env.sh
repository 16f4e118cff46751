# Sourced by the scripts: lets Open MPI run as root (CI, containers) and keeps
# hypre single-threaded (one MPI rank per core).
export OMPI_ALLOW_RUN_AS_ROOT=1
export OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OMPI_MCA_rmaps_base_oversubscribe=1
export OMP_NUM_THREADS=1
# mpirun aborting a job (a signal to mpirun, a failed rank) signals the ranks
# after this delay and kills them as much later: 10 s, not 1 s, lets a run
# stopped by SIGTERM finish its checkpoint (jobs/mpirun_stop_safe.sh).
export OMPI_MCA_odls_base_sigkill_timeout=${OMPI_MCA_odls_base_sigkill_timeout:-10}
