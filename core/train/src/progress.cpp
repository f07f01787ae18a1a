#include <onsac/train/progress.hpp>

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <csignal>

namespace onsac::train {

Progress::Progress(std::uint64_t total, std::FILE* out, double plain_interval)
    : Progress(total, ::isatty(::fileno(out)) != 0, out, plain_interval) {}

Progress::Progress(std::uint64_t total, bool is_terminal, std::FILE* out, double plain_interval)
    : total_(total), out_(out), tty_(is_terminal), plain_interval_(plain_interval) {
  start_ = last_draw_ = Clock::now();
}

std::string Progress::format_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const auto t = static_cast<long long>(std::llround(s));
  char buf[32];
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%lldh%02lldm", t / 3600, (t % 3600) / 60);
  else if (t >= 60)
    std::snprintf(buf, sizeof buf, "%lldm%02llds", t / 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%llds", t);
  return buf;
}

std::string Progress::line(std::uint64_t steps, const std::string& extra, double elapsed) const {
  const double pct = total_ ? 100.0 * static_cast<double>(steps) / static_cast<double>(total_) : 0;
  const double done_here = static_cast<double>(steps - start_steps_);
  const double rate = elapsed > 0 ? done_here / elapsed : 0.0;
  const double eta = rate > 0 && total_ > steps ? static_cast<double>(total_ - steps) / rate
                                                : (steps >= total_ ? 0 : NAN);
  char buf[160];
  std::snprintf(buf, sizeof buf, "%llu/%llu steps (%5.1f%%) | %.0f steps/s | ETA %s",
                static_cast<unsigned long long>(steps), static_cast<unsigned long long>(total_),
                pct, rate, format_duration(eta).c_str());
  std::string s = buf;
  if (!extra.empty()) s += " | " + extra;
  return s;
}

void Progress::update(std::uint64_t steps, const std::string& extra) {
  const auto now = Clock::now();
  if (!started_) {  // a resumed run's rate counts only what this process did
    started_ = true;
    start_steps_ = steps;
    start_ = now;
  }
  const double since_draw = std::chrono::duration<double>(now - last_draw_).count();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  if (tty_) {
    if (drawn_ && since_draw < 0.2) return;
    std::fprintf(out_, "\r\033[2K%s", line(steps, extra, elapsed).c_str());
  } else {
    if (drawn_ && since_draw < plain_interval_) return;
    std::fprintf(out_, "%s\n", line(steps, extra, elapsed).c_str());
  }
  std::fflush(out_);
  drawn_ = true;
  last_draw_ = now;
}

void Progress::finish(const std::string& final_line) {
  if (tty_ && drawn_) std::fprintf(out_, "\n");
  if (!final_line.empty()) std::fprintf(out_, "%s\n", final_line.c_str());
  std::fflush(out_);
}

namespace {
std::atomic<int> g_signal{0};
struct sigaction g_old_int, g_old_term;

bool g_installed_int = false, g_installed_term = false;

// Said at once (an iteration of the reference setting takes tens of seconds), with write(2): the
// one output call a signal handler may make.
constexpr char kAckInt[] =
    "\nonsac: stop requested (SIGINT): the checkpoint is written when the current iteration "
    "ends; send it again to stop at once without one\n";
constexpr char kAckTerm[] =
    "\nonsac: stop requested (SIGTERM): the checkpoint is written when the current iteration "
    "ends; send it again to stop at once without one\n";

extern "C" void on_stop_signal(int sig) {
  if (g_signal.load() == sig) {  // second time: give up at once
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    return;
  }
  g_signal.store(sig);
  const int saved = errno;  // the interrupted code may be about to read errno
  const char* msg = sig == SIGINT ? kAckInt : kAckTerm;
  const std::size_t n = sig == SIGINT ? sizeof kAckInt - 1 : sizeof kAckTerm - 1;
  [[maybe_unused]] const auto written = ::write(STDERR_FILENO, msg, n);
  errno = saved;
}

// Installs the handler for sig unless the process was started with sig ignored (e.g. a
// background job of a non-interactive shell, or under nohup-like launchers): that choice stays.
bool install(int sig, struct sigaction& old) {
  sigaction(sig, nullptr, &old);
  if (old.sa_handler == SIG_IGN) return false;
  struct sigaction sa = {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(sig, &sa, nullptr);
  return true;
}
}  // namespace

StopSignal::StopSignal() {
  g_signal.store(0);
  g_installed_int = install(SIGINT, g_old_int);
  g_installed_term = install(SIGTERM, g_old_term);
}

StopSignal::~StopSignal() {
  if (g_installed_int) sigaction(SIGINT, &g_old_int, nullptr);
  if (g_installed_term) sigaction(SIGTERM, &g_old_term, nullptr);
}

bool StopSignal::requested() const noexcept { return g_signal.load() != 0; }
int StopSignal::signal_number() const noexcept { return g_signal.load(); }

}  // namespace onsac::train
