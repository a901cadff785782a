#include "lbdem/core/Signals.hpp"

#include <csignal>
#include <ctime>
#include <initializer_list>

namespace lbdem::signals {

namespace {
volatile std::sig_atomic_t gStop = 0;
volatile std::sig_atomic_t gFirstSecond = 0; // CLOCK_MONOTONIC seconds of the first signal

long monotonicSeconds() {
    timespec t{};
    clock_gettime(CLOCK_MONOTONIC, &t); // async-signal-safe
    return static_cast<long>(t.tv_sec);
}

extern "C" void onStop(int sig) {
    if (gStop == 0) {
        gStop = sig;
        gFirstSecond = static_cast<std::sig_atomic_t>(monotonicSeconds());
        return;
    }
    // SIGUSR1 is the launcher's (cluster/mpirun.sh sends it again until the job ends): always a repeat
    if (sig == SIGUSR1 || static_cast<double>(monotonicSeconds() - gFirstSecond) < kRepeatGraceSeconds)
        return;
    struct sigaction dfl {};
    dfl.sa_handler = SIG_DFL;
    sigemptyset(&dfl.sa_mask);
    sigaction(sig, &dfl, nullptr);
    raise(sig);
}
} // namespace

void installStopHandlers() {
    struct sigaction sa {};
    sa.sa_handler = onStop;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART; // a system call the signal interrupts carries on (file writes, MPI)
    for (int sig : {SIGTERM, SIGINT, SIGUSR1}) sigaction(sig, &sa, nullptr);
}

int stopRequested() {
    return static_cast<int>(gStop);
}

const char* name(int sig) {
    return sig == SIGTERM ? "SIGTERM" : sig == SIGINT ? "SIGINT" : sig == SIGUSR1 ? "SIGUSR1" : "a signal";
}

} // namespace lbdem::signals
