#pragma once
// Sub-commands of the `bisnav` CLI. Each takes argv with argv[0] = the command word and returns the
// process exit code: 0 success, 1 runtime failure, 2 usage error (one-line reason on stderr).
namespace bisnav::cli {

int cmdKinematics(int argc, char** argv);
int cmdAvoid(int argc, char** argv);
int cmdSim(int argc, char** argv);
int cmdPlan(int argc, char** argv);
int cmdSlam(int argc, char** argv);

}  // namespace bisnav::cli
