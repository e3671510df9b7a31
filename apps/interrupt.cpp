#include "interrupt.h"

#include <signal.h>
#include <unistd.h>

#include <cstring>

namespace radmatch::cli {
namespace {

std::atomic<bool> g_stop{false};
std::atomic<int> g_signals{0};
imaging::TempFileRegistry* g_temps = nullptr;
struct sigaction g_old_int, g_old_term;

void on_signal(int) {
  // Only async-signal-safe calls here.
  if (g_signals.fetch_add(1) == 0) {
    g_stop.store(true);
    static const char msg[] = "\nradmatch: interrupted: finishing the images in progress (again to abort now)\n";
    [[maybe_unused]] const ssize_t n = ::write(STDERR_FILENO, msg, sizeof msg - 1);
    return;
  }
  if (g_temps) g_temps->abort_and_unlink_all();
  ::_exit(kInterruptedExit);
}

}  // namespace

InterruptGuard::InterruptGuard(imaging::TempFileRegistry* temps) {
  g_temps = temps;
  g_stop.store(false);
  g_signals.store(0);
  struct sigaction sa;
  std::memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGINT, &sa, &g_old_int);
  sigaction(SIGTERM, &sa, &g_old_term);
}

InterruptGuard::~InterruptGuard() {
  sigaction(SIGINT, &g_old_int, nullptr);
  sigaction(SIGTERM, &g_old_term, nullptr);
  g_temps = nullptr;
}

const std::atomic<bool>& InterruptGuard::stop_flag() { return g_stop; }

}  // namespace radmatch::cli
