// bisnav — command-line entry point: bisnav <command> [args...]
#include <cstdio>
#include <cstring>
#include <string_view>

#include "server/cli/commands.hpp"
#include "server/runtime/autonomous_driver.hpp"
#include "server/runtime/mapping_driver.hpp"

namespace {

struct Command {
  std::string_view name;
  int (*run)(int, char**);
  std::string_view help;
};

constexpr Command kCommands[] = {
    {"avoid", bisnav::cli::cmdAvoid, "avoid --sectors d1,..,dN --desired v,phi [--vehicle y] [--json]   Bayesian obstacle avoidance"},
    {"kinematics", bisnav::cli::cmdKinematics, "kinematics flat ...   flat-output geometry of a vehicle"},
    {"plan", bisnav::cli::cmdPlan, "plan [bench] --map ... --start x,y,th --goal x,y,th   motion planner (issue 5)"},
    {"slam", bisnav::cli::cmdSlam, "slam replay|convert ...   landmark SLAM log replay, Victoria Park conversion"},
    {"sim", bisnav::cli::cmdSim, "sim run|batch <scenario.yaml> ...   headless simulator scenario runs"},
};

void usage(std::FILE* out) {
  std::fprintf(out, "usage: bisnav [--version] <command> [args...]\n\ncommands:\n");
  for (const auto& c : kCommands) std::fprintf(out, "  %.*s\n", static_cast<int>(c.help.size()), c.help.data());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    usage(stderr);
    return 2;
  }
  const std::string_view first = argv[1];
  if (first == "--version" || first == "version") {
    std::printf("bisnav %s\n", BISNAV_VERSION);
    return 0;
  }
  if (first == "--help" || first == "-h" || first == "help") {
    usage(stdout);
    return 0;
  }
  // Issue 4: the "mapping" scenario driver, with `bisnav sim run ... --save-map <file>`.
  if (first == "sim") argc = 1 + bisnav::prepareSimMappingArgs(argc - 1, argv + 1);
  // Issue 6: the "autonomous" scenario driver (mission runner in simulation).
  if (first == "sim") bisnav::registerAutonomousDriver();
  for (const auto& c : kCommands) {
    if (c.name == first) return c.run(argc - 1, argv + 1);
  }
  std::fprintf(stderr, "bisnav: unknown command '%s' (try bisnav --help)\n", argv[1]);
  return 2;
}
