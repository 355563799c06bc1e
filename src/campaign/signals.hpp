// SIGTERM and SIGUSR1 (what Slurm sends before the time limit) only set a flag;
// the scheduler polls it and winds the campaign down cleanly.
#pragma once

namespace vibrobed::campaign {

void InstallStopSignals();
bool StopSignalled();
int StopSignalNumber();  // 0 when none arrived
void ResetStopSignal();  // tests

}  // namespace vibrobed::campaign
