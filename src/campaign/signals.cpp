#include "signals.hpp"

#include <csignal>

namespace vibrobed::campaign {
namespace {
volatile std::sig_atomic_t g_signal = 0;
extern "C" void OnStopSignal(int number) { g_signal = number; }
}  // namespace

void InstallStopSignals() {
  struct sigaction action {};
  action.sa_handler = OnStopSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGUSR1, &action, nullptr);
  sigaction(SIGINT, &action, nullptr);
}

bool StopSignalled() { return g_signal != 0; }
int StopSignalNumber() { return g_signal; }
void ResetStopSignal() { g_signal = 0; }

}  // namespace vibrobed::campaign
