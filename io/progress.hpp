#pragma once
// Progress of a run: on a terminal one line rewritten in place (simulated
// time, steps/s, ETA); elsewhere (a log file, CI) a plain line every
// `plain_interval` seconds of wall time.
#include <chrono>
#include <cstdint>
#include <ostream>
#include <string>

namespace talus::io {

// "1h02m", "3m05s", "12.3s"
std::string format_duration(double seconds);

class ProgressReporter {
 public:
  // `end_time`: simulated time at which the run ends at the latest;
  // `bounded_only`: the run may end earlier (until rest), so the ETA is an upper bound.
  ProgressReporter(std::ostream& out, bool terminal, double end_time, bool bounded_only,
                   double plain_interval = 10.0);
  void update(double simulated_time, std::int64_t steps, bool force = false);
  void finish(double simulated_time, std::int64_t steps, const std::string& note);
  double elapsed() const;

 private:
  std::string line(double simulated_time, std::int64_t steps) const;
  std::ostream& out_;
  bool terminal_;
  double end_time_;
  bool bounded_only_;
  double plain_interval_;
  std::chrono::steady_clock::time_point start_;
  double last_report_ = -1e30;
  std::int64_t first_steps_ = -1;
  double first_elapsed_ = 0.0;
  double first_time_ = 0.0;
};

}  // namespace talus::io
