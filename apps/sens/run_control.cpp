#include "run_control.hpp"

#include <fmt/format.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace sens::cli {

namespace {

volatile sig_atomic_t g_signal = 0;
volatile sig_atomic_t g_cooperative = 0;

// Only async-signal-safe calls here: write, _exit.
void on_signal(int sig) {
  if (!g_cooperative || g_signal != 0) {
    const char* msg = sig == SIGINT    ? "sens: interrupted by SIGINT\n"
                      : sig == SIGTERM ? "sens: interrupted by SIGTERM\n"
                                       : "sens: interrupted by SIGHUP\n";
    ssize_t ignored = write(STDERR_FILENO, msg, std::strlen(msg));
    (void)ignored;
    _exit(128 + sig);
  }
  g_signal = sig;
}

}  // namespace

void install_interrupt_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction old {};
    // A signal ignored by the parent (nohup, a background job) stays ignored.
    if (sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) continue;
    sigaction(sig, &sa, nullptr);
  }
}

int interrupt_signal() noexcept { return g_signal; }

std::string signal_name(int signal) {
  switch (signal) {
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    case SIGHUP:
      return "SIGHUP";
    default:
      return fmt::format("signal {}", signal);
  }
}

void check_interrupted(const std::string& where) {
  if (const int sig = interrupt_signal()) throw Interrupted{sig, where};
}

CooperativeScope::CooperativeScope() { g_cooperative = 1; }
CooperativeScope::~CooperativeScope() { g_cooperative = 0; }

ProgressMonitor::ProgressMonitor(bool forced)
    : m_forced(forced),
      m_terminal(isatty(STDERR_FILENO) == 1),
      m_start(std::chrono::steady_clock::now()),
      m_last_draw(m_start) {}

ProgressMonitor::~ProgressMonitor() { finish(); }

bool ProgressMonitor::progress(double t, double t0, double tf, long steps) {
  m_t = t;
  ++m_calls;
  if (interrupt_signal() != 0) return false;
  if (!m_forced && !m_terminal) return true;
  const auto now = std::chrono::steady_clock::now();
  if (!m_forced && now - m_start < std::chrono::seconds(1)) return true;
  if (m_drawn && now - m_last_draw < std::chrono::milliseconds(100)) return true;
  const double fraction = tf == t0 ? 1.0 : std::clamp((t - t0) / (tf - t0), 0.0, 1.0);
  const std::string text =
      fmt::format("sens: t = {:.6g}  ({:.1f} % of [{:.6g}, {:.6g}])  {} steps", t, 100.0 * fraction, t0, tf, steps);
  // '\r', the text, and blanks over what is left of a longer previous line.
  std::string line(1, '\r');
  line += text;
  if (text.size() < m_width) line.append(m_width - text.size(), ' ');
  ssize_t ignored = write(STDERR_FILENO, line.data(), line.size());
  (void)ignored;
  const std::size_t width = text.size();
  m_width = width;
  m_drawn = true;
  m_last_draw = now;
  return true;
}

void ProgressMonitor::finish() noexcept {
  if (!m_drawn) return;
  std::string blank(m_width + 2, ' ');
  blank.front() = blank.back() = '\r';
  ssize_t ignored = write(STDERR_FILENO, blank.data(), blank.size());
  (void)ignored;
  m_drawn = false;
  m_width = 0;
}

}  // namespace sens::cli
