// The live progress display of a training run: one line redrawn in place on a terminal, plain
// periodic lines otherwise (log files, CI). Writes to the FILE it is given (stderr by default).
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace onsac::train {

class Progress {
 public:
  // `total` is the budget in env steps; `plain_interval` the seconds between plain lines.
  Progress(std::uint64_t total, std::FILE* out = stderr, double plain_interval = 30.0);
  Progress(std::uint64_t total, bool is_terminal, std::FILE* out, double plain_interval);

  // Reports the state after an iteration; draws at most every 0.2 s on a terminal.
  void update(std::uint64_t steps, const std::string& extra);
  // Ends the display (newline on a terminal) and prints `final_line`.
  void finish(const std::string& final_line);

  // "1h02m", "3m07s", "12s".
  static std::string format_duration(double seconds);
  // The line as it would be drawn (for tests).
  std::string line(std::uint64_t steps, const std::string& extra, double elapsed) const;

 private:
  using Clock = std::chrono::steady_clock;
  std::uint64_t total_;
  std::FILE* out_;
  bool tty_;
  double plain_interval_;
  Clock::time_point start_, last_draw_;
  bool drawn_ = false;
  std::uint64_t start_steps_ = 0;
  bool started_ = false;
};

// SIGINT / SIGTERM turn into a flag the training loop polls between iterations, so that it can
// write a checkpoint and exit cleanly. A second signal of the same kind aborts at once.
class StopSignal {
 public:
  StopSignal();   // installs the handlers
  ~StopSignal();  // restores the previous ones
  StopSignal(const StopSignal&) = delete;
  StopSignal& operator=(const StopSignal&) = delete;

  bool requested() const noexcept;
  int signal_number() const noexcept;  // 0 when none
};

}  // namespace onsac::train
