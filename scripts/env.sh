# Sourced by the scripts: lets Open MPI run as root (CI, containers) and keeps
# hypre single-threaded (one MPI rank per core).
export OMPI_ALLOW_RUN_AS_ROOT=1
export OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OMPI_MCA_rmaps_base_oversubscribe=1
export OMP_NUM_THREADS=1
