// A sweep on this machine: the runs that are not done, --jobs at a time,
// each a `talus sweep task` child; one progress line for the whole sweep.
// The ETA scales each remaining run's planned grain-steps by the wall time
// per grain-step of the runs finished so far (before the first ends, by the
// cost model's prediction where there is one).
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>
#include <thread>

#include "app/child_process.hpp"
#include "app/commands.hpp"
#include "io/progress.hpp"
#include "io/sweep.hpp"

namespace talus::app {

namespace {

volatile sig_atomic_t sweep_signal = 0;
extern "C" void note_sweep_signal(int sig) { sweep_signal = sig; }

using Clock = std::chrono::steady_clock;

struct Running {
  pid_t pid;
  std::size_t entry;
  Clock::time_point start;
};

// A "running" state left by a task on this host that is gone (killed, the
// machine restarted): the run can go on from its checkpoint. A task on
// another host, or alive here, is left alone.
bool abandoned(const std::string& reason) {
  std::istringstream in(reason);
  std::string word, host;
  long pid = 0;
  if (!(in >> word >> pid >> word >> host) || word != "on") return true;
  return host == host_name() && ::kill(static_cast<pid_t>(pid), 0) != 0;
}

double work(const io::ManifestEntry& e) { return static_cast<double>(e.grains) * static_cast<double>(e.steps); }

}  // namespace

int run_sweep_locally(const std::string& dir, int jobs, int threads, bool retry_failed) {
  std::vector<io::ManifestEntry> entries = io::refresh_manifest(dir);
  if (threads <= 0) threads = std::max(1, static_cast<int>(std::thread::hardware_concurrency()) / jobs);
  std::vector<std::size_t> queue;
  int skipped_failed = 0, elsewhere = 0;
  for (std::size_t k = 0; k < entries.size(); ++k) {
    const io::ManifestEntry& e = entries[k];
    if (e.state == io::RunState::Done) continue;
    if (e.state == io::RunState::Failed && !retry_failed) {
      ++skipped_failed;
      continue;
    }
    if (e.state == io::RunState::Running && !abandoned(e.reason)) {
      ++elsewhere;
      continue;
    }
    queue.push_back(k);
  }
  if (skipped_failed)
    std::cerr << "sweep      " << skipped_failed << " failed run(s) left as they are (--retry-failed runs them again; "
              << "talus sweep status " << dir << " says why they failed)\n";
  if (elsewhere) std::cerr << "sweep      " << elsewhere << " run(s) running in another process, left to it\n";

  struct sigaction action {};
  action.sa_handler = note_sweep_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);

  const bool terminal = isatty(STDERR_FILENO) != 0;
  const auto sweep_start = Clock::now();
  auto last_line = Clock::now() - std::chrono::hours(1);
  double finished_work = 0, finished_seconds = 0;
  double predicted_left = 0;  // s, from the cost model, of the runs not ended
  bool predicted_known = true;
  for (std::size_t k : queue) {
    predicted_known = predicted_known && entries[k].predicted_seconds >= 0;
    predicted_left += entries[k].predicted_seconds;
  }
  std::map<io::RunState, int> ended;
  std::vector<Running> running;
  std::size_t next = 0;
  bool forwarded = false;
  const std::string self = own_executable();

  auto eta = [&]() -> std::string {
    double left_work = 0;
    for (std::size_t k = next; k < queue.size(); ++k) left_work += work(entries[queue[k]]);
    double left_seconds = 0;
    if (finished_work > 0) {
      const double rate = finished_seconds / finished_work;
      left_seconds = left_work * rate;
      for (const Running& r : running)
        left_seconds += std::max(0.0, work(entries[r.entry]) * rate -
                                          std::chrono::duration<double>(Clock::now() - r.start).count());
    } else if (predicted_known && predicted_left > 0) {
      left_seconds = predicted_left;
      for (const Running& r : running) left_seconds -= std::chrono::duration<double>(Clock::now() - r.start).count();
    } else {
      return "ETA after the first run ends";
    }
    return "ETA " + io::format_duration(std::max(0.0, left_seconds) / jobs);
  };
  auto progress = [&](bool force) {
    const auto now = Clock::now();
    if (!force && now - last_line < std::chrono::seconds(terminal ? 1 : 60)) return;
    last_line = now;
    std::ostringstream line;
    line << "sweep      " << ended[io::RunState::Done] << " done, " << running.size() << " running, "
         << queue.size() - next << " to go";
    if (ended[io::RunState::Failed]) line << ", " << ended[io::RunState::Failed] << " failed";
    if (ended[io::RunState::Stopped]) line << ", " << ended[io::RunState::Stopped] << " stopped";
    line << "; " << io::format_duration(std::chrono::duration<double>(now - sweep_start).count()) << " elapsed, "
         << eta();
    std::cerr << (terminal ? "\r" + line.str() + "\033[K" : line.str() + "\n") << std::flush;
  };
  auto say = [&](const std::string& text) { std::cerr << (terminal ? "\r\033[K" : "") << text << "\n"; };

  // After a signal no run starts: the loop ends once the running ones have stopped, pending runs left pending.
  while ((!sweep_signal && next < queue.size()) || !running.empty()) {
    if (sweep_signal && !forwarded) {
      // Each task passes it on to its run, which ends with a checkpoint.
      for (const Running& r : running) ::kill(r.pid, SIGTERM);
      forwarded = true;
      say("sweep      stopping: each running run ends with a checkpoint; run the sweep again to go on");
    }
    while (!sweep_signal && next < queue.size() && running.size() < static_cast<std::size_t>(jobs)) {
      const std::size_t k = queue[next++];
      const io::ManifestEntry& e = entries[k];
      std::vector<std::string> command{self, "sweep", "task", dir, e.id, "--threads", std::to_string(threads)};
      running.push_back({start_child(command, io::run_log_path(dir, e.id)), k, Clock::now()});
      say("start      " + e.id + " (" + std::to_string(e.grains) + " grains, " + std::to_string(e.steps) + " steps" +
          (e.state == io::RunState::Stopped || e.state == io::RunState::Running ? ", resumed" : "") + ")");
    }
    for (std::size_t r = 0; r < running.size();) {
      ChildEnd end;
      if (!poll_child(running[r].pid, end)) {
        ++r;
        continue;
      }
      io::ManifestEntry& e = entries[running[r].entry];
      const io::StateRecord state = io::read_run_state(dir, e.id);
      e.state = state.state == io::RunState::Running ? io::RunState::Failed : state.state;
      e.reason = state.state == io::RunState::Running ? "its task ended without a state (exit " +
                                                            std::to_string(end.code) + ")" : state.reason;
      const double seconds = std::chrono::duration<double>(Clock::now() - running[r].start).count();
      ++ended[e.state];
      predicted_left -= e.predicted_seconds;
      if (e.state == io::RunState::Done) {
        finished_work += work(e);
        finished_seconds += seconds;
      }
      say(io::state_name(e.state) + std::string(11 - std::min<std::size_t>(10, io::state_name(e.state).size()), ' ') +
          e.id + " after " + io::format_duration(seconds) +
          (e.state == io::RunState::Done ? "" : ": " + e.reason));
      io::write_manifest(dir, io::refresh_manifest(dir));
      running.erase(running.begin() + static_cast<std::ptrdiff_t>(r));
    }
    progress(false);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  entries = io::refresh_manifest(dir);
  io::write_manifest(dir, entries);
  say("sweep      " + dir + ": " + io::state_counts(entries) + " (" +
      io::format_duration(std::chrono::duration<double>(Clock::now() - sweep_start).count()) + ")");
  for (const io::ManifestEntry& e : entries)
    if (e.state == io::RunState::Failed) say("failed     " + e.id + ": " + e.reason);
  if (sweep_signal) return kExitInterrupted;
  for (const io::ManifestEntry& e : entries)
    if (e.state == io::RunState::Failed) return kExitFailure;
  for (const io::ManifestEntry& e : entries)
    if (e.state != io::RunState::Done) return kExitStoppedOnTime;
  return kExitOk;
}

}  // namespace talus::app
