#include "dembond/stop.hpp"

#include <atomic>
#include <csignal>
#include <unistd.h>

namespace dembond {

namespace {
std::atomic<bool> g_stop{false};

// the first SIGINT, SIGTERM or SIGHUP asks for a stop at the end of the step; a second SIGINT
// (Ctrl-C again: the user will not wait) ends the process at once, with the status of Ctrl-C

extern "C" void on_interrupt(int sig) {
    if (sig == SIGINT && g_stop.exchange(true)) ::_exit(130);
    g_stop.store(true);
}
}  // namespace

void request_stop() { g_stop.store(true); }
void clear_stop_request() { g_stop.store(false); }
bool stop_requested() { return g_stop.load(); }
void install_interrupt_handler() {
    std::signal(SIGINT, on_interrupt);
    std::signal(SIGTERM, on_interrupt);
    std::signal(SIGHUP, on_interrupt);  // the terminal closed: stop cleanly too
}

}  // namespace dembond
