#include "engine/sim/stop_signal.hpp"

#include <csignal>
#include <utility>

namespace htmsph {

namespace {

// A signal handler can reach only static storage; lock-free, so async-signal-safe.
std::atomic<int> g_stop{0};
static_assert(std::atomic<int>::is_always_lock_free);
struct sigaction g_previous_int {};
struct sigaction g_previous_term {};

extern "C" void on_stop_signal(int signo) { g_stop.store(signo); }

}  // namespace

StopOnSignals::StopOnSignals() {
  g_stop.store(0);
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND;  // a second signal takes the default action: the process ends
  // A signal the process was started ignoring (SIGINT of a background job) stays ignored.
  for (const auto& [signo, previous] : {std::pair{SIGINT, &g_previous_int},
                                        std::pair{SIGTERM, &g_previous_term}}) {
    sigaction(signo, nullptr, previous);
    if (previous->sa_handler != SIG_IGN) sigaction(signo, &sa, nullptr);
  }
}

StopOnSignals::~StopOnSignals() {
  sigaction(SIGINT, &g_previous_int, nullptr);
  sigaction(SIGTERM, &g_previous_term, nullptr);
}

const std::atomic<int>* StopOnSignals::flag() const { return &g_stop; }

}  // namespace htmsph
