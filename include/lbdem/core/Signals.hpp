// Stop requests: SIGTERM, SIGINT and SIGUSR1 ask the run to finish its step, write a checkpoint
// and exit with code 5. The handlers are installed once, right after MPI_Init, so a signal that
// comes while the scene is read or the bed is loaded is kept until the run polls it (every rank
// polls together, in one small reduction, so all stop at the same step). Repeats of a signal
// within kRepeatGraceSeconds of the first are ignored (a batch system and mpirun may both deliver
// one, milliseconds apart), and so is every repeat of SIGUSR1 (cluster/mpirun.sh sends it again
// until the job ends); a SIGTERM or SIGINT after that takes its default action and ends the process.
#pragma once

namespace lbdem::signals {

inline constexpr double kRepeatGraceSeconds = 30.0;

void installStopHandlers();
/// The first stop signal received (0: none).
int stopRequested();
const char* name(int sig);

} // namespace lbdem::signals
