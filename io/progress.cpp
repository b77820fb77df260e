#include "io/progress.hpp"

#include <cmath>
#include <cstdio>

namespace talus::io {

std::string format_duration(double seconds) {
  char buffer[32];
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  if (seconds < 60) {
    std::snprintf(buffer, sizeof buffer, "%.1fs", seconds);
  } else if (seconds < 3600) {
    std::snprintf(buffer, sizeof buffer, "%dm%02ds", static_cast<int>(seconds / 60), static_cast<int>(seconds) % 60);
  } else {
    std::snprintf(buffer, sizeof buffer, "%dh%02dm", static_cast<int>(seconds / 3600),
                  static_cast<int>(seconds / 60) % 60);
  }
  return buffer;
}

ProgressReporter::ProgressReporter(std::ostream& out, bool terminal, double end_time, bool bounded_only,
                                   double plain_interval)
    : out_(out),
      terminal_(terminal),
      end_time_(end_time),
      bounded_only_(bounded_only),
      plain_interval_(plain_interval),
      start_(std::chrono::steady_clock::now()) {}

double ProgressReporter::elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

std::string ProgressReporter::line(double simulated_time, std::int64_t steps) const {
  const double wall = elapsed();
  // Rates from the first report on, so start-up (device set-up, first list build) does not skew them.
  const double span = wall - first_elapsed_;
  const double rate = span > 0 ? static_cast<double>(steps - first_steps_) / span : 0.0;
  const double sim_rate = span > 0 ? (simulated_time - first_time_) / span : 0.0;
  const double eta = sim_rate > 0 ? (end_time_ - simulated_time) / sim_rate : -1.0;
  char buffer[160];
  std::snprintf(buffer, sizeof buffer, "t = %.4g / %.4g s (%3.0f%%)  %lld steps  %.3g steps/s  elapsed %s  ETA %s%s",
                simulated_time, end_time_, end_time_ > 0 ? 100.0 * simulated_time / end_time_ : 0.0,
                static_cast<long long>(steps), rate, format_duration(wall).c_str(),
                bounded_only_ ? "<= " : "", eta < 0 ? "?" : format_duration(eta).c_str());
  return buffer;
}

void ProgressReporter::update(double simulated_time, std::int64_t steps, bool force) {
  const double now = elapsed();
  if (first_steps_ < 0) {
    first_steps_ = steps;
    first_elapsed_ = now;
    first_time_ = simulated_time;
  }
  const double interval = terminal_ ? 0.25 : plain_interval_;
  if (!force && now - last_report_ < interval) return;
  last_report_ = now;
  if (terminal_) {
    out_ << "\r\033[K" << line(simulated_time, steps) << std::flush;
  } else {
    out_ << line(simulated_time, steps) << "\n" << std::flush;
  }
}

void ProgressReporter::finish(double simulated_time, std::int64_t steps, const std::string& note) {
  if (terminal_) out_ << "\r\033[K";
  out_ << line(simulated_time, steps) << "\n" << note << "\n" << std::flush;
}

}  // namespace talus::io
