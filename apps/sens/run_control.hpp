// sens CLI: stopping a run on Ctrl-C or SIGTERM, and the progress line.
//
// install_interrupt_handlers() (main, once) catches SIGINT, SIGTERM and SIGHUP. What a signal does
// depends on the phase:
//   - by default (loading plugins, an IPOPT solve, which cannot be stopped from outside) the
//     process ends at once with one line "sens: interrupted by SIGINT" and status 128 + signal;
//     nothing has been written at that point (outputs are only written by OutputSet::commit,
//     which blocks these signals);
//   - inside a CooperativeScope (a propagation whose backend reports to a ProgressMonitor) the
//     signal is only recorded: the monitor stops the propagation at its next report (every few
//     dozen steps), the command unwinds, removes what it staged and main prints
//     "sens: interrupted by SIGINT at t = ..." with status 128 + signal. A second signal ends the
//     process at once.
#pragma once

#include <fmt/format.h>

#include <chrono>
#include <sens/error.hpp>
#include <sens/problem.hpp>
#include <string>

namespace sens::cli {

void install_interrupt_handlers();

// The signal received (SIGINT, SIGTERM, SIGHUP), or 0.
[[nodiscard]] int interrupt_signal() noexcept;

// Thrown by check_interrupted() (and by the commands when a propagation was cancelled by a
// signal); main turns it into the one line and the exit status.
struct Interrupted {
  int signal = 0;
  std::string where;  // e.g. "at t = 1234.5", may be empty
};
void check_interrupted(const std::string& where = {});
[[nodiscard]] std::string signal_name(int signal);

class CooperativeScope {
 public:
  CooperativeScope();
  ~CooperativeScope();
  CooperativeScope(const CooperativeScope&) = delete;
  CooperativeScope& operator=(const CooperativeScope&) = delete;
};

// Problem::monitor of the CLI: returns false once a signal arrived, and draws the progress line on
// standard error, one line rewritten with '\r' at most 10 times a second and cleared by finish():
//   sens: t = 1.2345e+05  (33.6 % of [0, 3.672e+05])  12345 steps
// when `forced` (--progress), or when standard error is a terminal and the run has lasted more
// than a second.
class ProgressMonitor final : public Monitor {
 public:
  explicit ProgressMonitor(bool forced);
  ~ProgressMonitor() override;
  ProgressMonitor(const ProgressMonitor&) = delete;
  ProgressMonitor& operator=(const ProgressMonitor&) = delete;

  bool progress(double t, double t0, double tf, long steps) override;
  void finish() noexcept;  // clears the line
  [[nodiscard]] double last_time() const noexcept { return m_t; }
  [[nodiscard]] bool reported() const noexcept { return m_calls > 0; }

 private:
  bool m_forced, m_terminal;
  std::chrono::steady_clock::time_point m_start, m_last_draw;
  bool m_drawn = false;
  std::size_t m_width = 0;
  double m_t = 0.0;
  long m_calls = 0;
};

// Runs `work(monitor)` (a propagation or a validation whose Problem::monitor is `monitor`) with the
// progress line of ProgressMonitor(progress); a run that a signal cancelled becomes Interrupted,
// naming where it stopped. Call it inside a CooperativeScope.
template <class Work>
auto run_monitored(bool progress, Work&& work) {
  ProgressMonitor monitor(progress);
  try {
    auto result = work(monitor);
    monitor.finish();
    check_interrupted("after the propagation");
    return result;
  } catch (const Error& e) {
    monitor.finish();
    if (e.kind() == ErrorKind::cancelled) check_interrupted(fmt::format("at t = {}", monitor.last_time()));
    throw;
  }
}

}  // namespace sens::cli
