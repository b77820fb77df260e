#pragma once
// A suite's work directory and files in it, for the suites that run talus or
// write files: TMPDIR/talus_<suite executable>_<pid>, made empty at first use
// and removed when every test passed (a failure leaves it to look at).
#include <errno.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace talus::test {

inline std::filesystem::path work_dir() {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path d = std::filesystem::temp_directory_path() /
                                    ("talus_" + std::string(program_invocation_short_name) + "_" +
                                     std::to_string(::getpid()));
    std::filesystem::remove_all(d);
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

class RemoveWorkDirectoryOnSuccess : public ::testing::Environment {
 public:
  void TearDown() override {
    if (::testing::UnitTest::GetInstance()->Passed()) std::filesystem::remove_all(work_dir());
  }
};
inline ::testing::Environment* const kWorkDirectoryCleanup =
    ::testing::AddGlobalTestEnvironment(new RemoveWorkDirectoryOnSuccess);

// NAME in the work directory, holding TEXT.
inline std::filesystem::path write_file(const std::string& name, const std::string& text) {
  const std::filesystem::path path = work_dir() / name;
  std::ofstream(path) << text;
  return path;
}

inline std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace talus::test
