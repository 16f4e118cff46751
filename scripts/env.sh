# Sourced by the scripts: lets Open MPI run as root (CI, containers) and keeps
# hypre single-threaded (one MPI rank per core).
export OMPI_ALLOW_RUN_AS_ROOT=1
export OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OMPI_MCA_rmaps_base_oversubscribe=1
export OMP_NUM_THREADS=1
# (The launchers that pass stop signals on, jobs/mpirun_stop_safe.sh and
# jobs/sweep_local.sh, set Open MPI's kill delay themselves, so that a run
# stopped by a signal finishes its checkpoint; here it stays Open MPI's 1 s, so
# that a failed 2-rank run ends at once.)
