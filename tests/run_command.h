#pragma once
// Runs a shell command for the tests of the command-line tools: its exit code and its stdout and
// stderr together.
#include <cstdio>
#include <string>

#include <sys/wait.h>

namespace sparsemorph::test {

struct CommandResult {
  int exitCode = -1;  // -1: it did not exit normally
  std::string output;
};

inline CommandResult runCommand(const std::string& command) {
  CommandResult r;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return r;
  char buffer[4096];
  while (std::fgets(buffer, sizeof buffer, pipe)) r.output += buffer;
  const int status = ::pclose(pipe);
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace sparsemorph::test
