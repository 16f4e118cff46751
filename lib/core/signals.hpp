// The signals a batch scheduler sends before it stops a job (SIGTERM, SIGUSR1,
// SIGUSR2) and Ctrl-C (SIGINT): the handler only records the signal; the time
// loop checks it at the end of every step (all ranks agree through one
// reduction), writes a checkpoint and exits with status 3.
#pragma once

namespace rf {

void InstallSignalHandlers();
// The last signal received by this process (0: none).
int SignalReceived();

}  // namespace rf
