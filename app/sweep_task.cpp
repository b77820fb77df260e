// One run of a sweep directory: `talus run` of its resolved scene (resumed
// in place from its checkpoint when an earlier piece stopped), then `talus
// analyze` for a column, each a child process whose output goes to the
// run's log; the state file records how it ended. A signal the task gets
// (Ctrl-C, Slurm's SIGTERM at the time limit) is passed to the child, which
// ends with a checkpoint.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "app/child_process.hpp"
#include "app/commands.hpp"
#include "io/h5_file.hpp"
#include "io/progress.hpp"
#include "io/scene_parser.hpp"
#include "io/scene_schema.hpp"
#include "io/sweep.hpp"

namespace talus::app {

namespace {

namespace fs = std::filesystem;

volatile sig_atomic_t current_child = 0;
volatile sig_atomic_t signal_received = 0;

extern "C" void pass_signal_to_child(int sig) {
  signal_received = sig;
  if (current_child > 0) ::kill(static_cast<pid_t>(current_child), sig);
}

std::string now_utc() {
  const std::time_t t = std::time(nullptr);
  char text[32];
  std::strftime(text, sizeof(text), "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return text;
}

bool run_file_complete(const std::string& run_dir) {
  const std::string path = run_dir + "/run.h5";
  std::error_code ec;
  if (!fs::exists(path, ec)) return false;
  try {
    io::h5::Handle file = io::h5::open_file(path, false);
    return io::h5::has_attribute(file.id(), "complete") && io::h5::read_int_attribute(file.id(), "complete") != 0;
  } catch (const std::exception&) {
    return false;  // unreadable: the run is made again
  }
}

// The child's own message: the last "talus ...: " line it printed to the
// log after `offset`, else its last line.
std::string failure_message(const std::string& log, std::streamoff offset) {
  std::ifstream in(log);
  in.seekg(offset);
  std::string line, last, talus_line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    last = line;
    if (line.rfind("talus ", 0) == 0 && line.find(": ") != std::string::npos) talus_line = line;
  }
  return talus_line.empty() ? last : talus_line;
}

std::streamoff file_size(const std::string& path) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  return ec ? 0 : static_cast<std::streamoff>(size);
}

ChildEnd run_child(const std::vector<std::string>& arguments, const std::string& log) {
  std::ofstream(log, std::ios::app) << "== " << now_utc() << " " << command_line(arguments) << "\n";
  const pid_t pid = start_child(arguments, log);
  current_child = pid;
  if (signal_received) ::kill(pid, signal_received);  // a signal that came while it started
  const ChildEnd end = wait_child(pid);
  current_child = 0;
  return end;
}

std::string how_it_ended(const ChildEnd& end) {
  return end.signal ? "killed by signal " + std::to_string(end.signal) : "exit " + std::to_string(end.code);
}

}  // namespace

int run_sweep_task(const std::string& dir, const std::string& id, double stop_after, int threads) {
  const std::vector<io::ManifestEntry> entries = io::read_manifest(dir);
  if (std::none_of(entries.begin(), entries.end(), [&](const io::ManifestEntry& e) { return e.id == id; }))
    throw io::SweepError(io::manifest_path(dir) + ": no run has the id '" + id + "' (talus sweep status " + dir +
                         " lists them)");
  if (io::read_run_state(dir, id).state == io::RunState::Done) {
    std::cout << id << ": done already\n";
    return kExitOk;
  }
  const std::string scene_file = io::run_scene_path(dir, id), run_dir = io::run_directory(dir, id),
                    log = io::run_log_path(dir, id), checkpoint = run_dir + "/checkpoint.bin";
  fs::create_directories(fs::path(log).parent_path());
  io::write_run_state(dir, id, io::RunState::Running,
                      "pid " + std::to_string(::getpid()) + " on " + host_name() + " since " + now_utc());
  struct sigaction action {};
  action.sa_handler = pass_signal_to_child;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);

  const auto start = std::chrono::steady_clock::now();
  const std::string self = own_executable();
  std::error_code ec;
  if (!run_file_complete(run_dir)) {
    std::vector<std::string> command{self, "run", scene_file};
    if (fs::exists(checkpoint, ec))
      command.insert(command.end(), {"--resume", checkpoint});
    else
      command.insert(command.end(), {"--out", run_dir, "--force"});
    if (threads > 0) command.insert(command.end(), {"--threads", std::to_string(threads)});
    if (stop_after > 0) command.insert(command.end(), {"--stop-after", io::schema::format_number(stop_after)});
    const std::streamoff offset = file_size(log);
    const ChildEnd end = run_child(command, log);
    if (end.code == kExitStoppedOnTime || end.code == kExitInterrupted) {
      const bool on_time = end.code == kExitStoppedOnTime;
      io::write_run_state(dir, id, io::RunState::Stopped,
                          std::string(on_time ? "stopped on time" : "interrupted") + " after " +
                              io::format_duration(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()) +
                              ", with a checkpoint: run it again to resume");
      std::cout << id << ": stopped with a checkpoint\n";
      return end.code;
    }
    if (end.code != kExitOk) {
      const std::string reason = failure_message(log, offset) + " (talus run: " + how_it_ended(end) + "; " + log + ")";
      io::write_run_state(dir, id, io::RunState::Failed, reason);
      std::cout << id << ": failed: " << reason << "\n";
      return kExitFailure;
    }
  }
  // Scenes without a column have no run-out to measure.
  const io::Scene scene = io::parse_scene_file(scene_file);
  const bool column = std::any_of(scene.generators.begin(), scene.generators.end(),
                                  [](const io::Generator& g) { return g.type == io::GeneratorType::Column; });
  std::string note = "run ended";
  if (column) {
    const std::streamoff offset = file_size(log);
    const ChildEnd end = run_child({self, "analyze", run_dir, "--no-plots"}, log);
    if (end.code != kExitOk) {
      const std::string reason =
          "the run ended, its analysis failed: " + failure_message(log, offset) + " (" + how_it_ended(end) + ")";
      io::write_run_state(dir, id, io::RunState::Failed, reason);
      std::cout << id << ": " << reason << "\n";
      return kExitFailure;
    }
    note = "run and run-out analysis ended";
  }
  io::write_run_state(dir, id, io::RunState::Done,
                      note + " at " + now_utc() + " (this piece: " +
                          io::format_duration(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()) +
                          ")");
  std::cout << id << ": done\n";
  return kExitOk;
}

}  // namespace talus::app
