#pragma once
// Running the mimic executable (MIMIC_BINARY) from a test as a user would, through popen.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace mimic::testing_cli {

struct CliRun {
  int code = -1;    // exit status; -1 when the process did not exit normally
  std::string out;  // stdout (and stderr too, for runMimic)
  std::string err;  // stderr, for runMimicSplit only
};

inline CliRun runShell(const std::string& command) {
  CliRun r;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return r;
  char buffer[4096];
  size_t n;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) r.out.append(buffer, n);
  const int status = pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// `mimic ARGS` with stdout and stderr together in `out`.
inline CliRun runMimic(const std::string& args) {
  return runShell(std::string(MIMIC_BINARY) + " " + args + " 2>&1");
}

// `mimic ARGS` with stdout in `out` and stderr in `err`.
inline CliRun runMimicSplit(const std::string& args) {
  static int counter = 0;
  const std::filesystem::path errFile =
      std::filesystem::temp_directory_path() /
      ("mimic_cli_err_" + std::to_string(getpid()) + "_" + std::to_string(counter++));
  CliRun r = runShell(std::string(MIMIC_BINARY) + " " + args + " 2>" + errFile.string());
  std::ifstream err(errFile);
  r.err.assign(std::istreambuf_iterator<char>(err), {});
  std::filesystem::remove(errFile);
  return r;
}

}  // namespace mimic::testing_cli
