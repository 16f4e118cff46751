#include "core/signals.hpp"

#include <csignal>
#include <initializer_list>

namespace rf {
namespace {
volatile std::sig_atomic_t g_signal = 0;
extern "C" void Record(int sig) { g_signal = sig; }
}  // namespace

void InstallSignalHandlers() {
  struct sigaction sa {};
  sa.sa_handler = Record;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  for (int s : {SIGTERM, SIGUSR1, SIGUSR2, SIGINT, SIGHUP}) sigaction(s, &sa, nullptr);
}

int SignalReceived() { return (int)g_signal; }

void IgnoreStopSignals() {
  struct sigaction sa {};
  sa.sa_handler = SIG_IGN;
  sigemptyset(&sa.sa_mask);
  for (int s : {SIGTERM, SIGUSR1, SIGUSR2, SIGINT, SIGHUP}) sigaction(s, &sa, nullptr);
}

}  // namespace rf
