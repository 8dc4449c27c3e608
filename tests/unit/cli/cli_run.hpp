#pragma once
// Runs the real `bisnav` executable (BISNAV_BIN, set by CMake) with `args`, stderr folded into the output.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace bisnav::test {

struct CliRun {
  int code;
  std::string out;
};

inline CliRun runCli(const std::string& args) {
  const std::string cmd = std::string(BISNAV_BIN) + " " + args + " 2>&1";
  CliRun r{0, {}};
  FILE* p = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), p)) r.out += buf.data();
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace bisnav::test
