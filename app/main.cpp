// retinaflaps: detached retinal flaps in liquefied vitreous during saccades,
// with and without a scleral buckle (Kheirandish et al. 2022).
//
//   mpirun -n 2 build/app/retinaflaps -options_file petsc-options/<case>.opts
//
// Everything is configured through the PETSc options database; -help lists
// every option with its default (docs/OPTIONS.md explains them).
#include <cstdio>
#include <cstdlib>

#include "core/errors.hpp"
#include "core/options_files.hpp"
#include "core/signals.hpp"
#include "run/simulation.hpp"

static const char help[] =
    "retinaflaps: immersed-boundary model of detached retinal flaps during saccadic eye movements.\n"
    "Usage: mpirun -n <ranks> retinaflaps -options_file petsc-options/<case>.opts [options]\n"
    "   or: retinaflaps -case <name> [options]   (the case's documented defaults; -case <name> -help shows them)\n"
    "Run from the project's top directory (case files include other case files by their path).\n"
    "Documentation: README.md, docs/OPTIONS.md, docs/OUTPUT.md.\n\n";

static PetscErrorCode RunApplication(MPI_Comm comm, bool *interrupted) {
  PetscBool help_requested = PETSC_FALSE;
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsHasHelp(nullptr, &help_requested));
  if (help_requested) {
    PetscCall(rf::Simulation::PrintAllOptions(comm));
    PetscFunctionReturn(PETSC_SUCCESS);
  }
  rf::Simulation sim(comm);
  PetscCall(sim.Setup());
  PetscCall(sim.Run());
  *interrupted = sim.Interrupted();
  PetscFunctionReturn(PETSC_SUCCESS);
}

// The exit status, also written by rank 0 to $RF_EXIT_STATUS_FILE when it is
// set (jobs/mpirun_stop_safe.sh: mpirun reports 1 for a job it aborted on a
// signal even when the run wrote its checkpoint and ended with 3).
static int Exit(int status, int rank) {
  const char *file = std::getenv("RF_EXIT_STATUS_FILE");
  if (file && *file && rank == 0)
    if (FILE *f = std::fopen(file, "w")) {
      std::fprintf(f, "%d\n", status);
      std::fclose(f);
    }
  return status;
}

int main(int argc, char **argv) {
  if (rf::CheckOptionsFiles(argc, argv)) return Exit(rf::kExitInput, rf::LauncherRank());
  // MPI before PETSc, so that MPI_Finalize (where a rank waits for the
  // others) comes after PetscFinalize, with the stop signals ignored.
  MPI_Init(&argc, &argv);
  PetscCall(PetscInitialize(&argc, &argv, nullptr, help));
  PetscCall(rf::PushErrorHandler());
  bool interrupted = false;
  int rank = 0;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  const PetscErrorCode ierr = RunApplication(PETSC_COMM_WORLD, &interrupted);
  rf::IgnoreStopSignals();
  PetscCall(PetscFinalize());
  rf::IgnoreStopSignals();
  const int status = Exit(ierr ? rf::ExitStatusFor(ierr) : (interrupted ? rf::kExitInterrupted : rf::kExitOk), rank);
  MPI_Finalize();
  return status;
}
