#pragma once
// Running the cpsm program from black-box tests.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace cpsm::testing_support {

struct CommandResult {
  int status;
  std::string output;  ///< stdout and stderr
};

/// This test process's own scratch directory (ctest -j runs tests in parallel processes, so no
/// two of them share a path), removed when the process ends unless a test failed (then it is
/// kept to look at).
inline std::filesystem::path scratch_dir() {
  struct Scratch {
    std::filesystem::path dir = std::filesystem::temp_directory_path() / ("cpsm_test_" + std::to_string(::getpid()));
    Scratch() { std::filesystem::create_directories(dir); }
    ~Scratch() {
      if (!::testing::UnitTest::GetInstance()->Passed()) return;
      std::error_code ignored;
      std::filesystem::remove_all(dir, ignored);
    }
  };
  static const Scratch scratch;
  std::filesystem::create_directories(scratch.dir);  // (a test may have removed it)
  return scratch.dir;
}

/// Runs a shell command line; output captured through a file named after `log`.
inline CommandResult run_command(const std::string& command, const std::string& log = "cpsm_cli_test.log") {
  const std::filesystem::path file = scratch_dir() / log;
  const std::string cmd = command + " > " + file.string() + " 2>&1";
  const int raw = std::system(cmd.c_str());
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, text.str()};
}

/// Runs the cpsm program with these arguments.
inline CommandResult run(const std::string& args) { return run_command(std::string(CPSM_BINARY) + " " + args); }

inline std::string read(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// A file in the tests' scratch directory.
inline std::filesystem::path temp(const std::string& name) { return scratch_dir() / name; }

}  // namespace cpsm::testing_support
