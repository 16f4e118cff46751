// The signals a batch scheduler sends before it stops a job (SIGTERM, SIGUSR1,
// SIGUSR2), Ctrl-C (SIGINT) and a closed terminal (SIGHUP): the handler only records the signal; the time
// loop checks it at the end of every step (all ranks agree through one
// reduction), writes a checkpoint and exits with status 3.
#pragma once

namespace rf {

void InstallSignalHandlers();
// The last signal received by this process (0: none).
int SignalReceived();
// Once the run has ended (its checkpoint written): the same signals ignored,
// so that a second one during the shutdown (PETSc restores the default
// actions in PetscFinalize) cannot kill a rank that is about to exit with 3.
void IgnoreStopSignals();

}  // namespace rf
