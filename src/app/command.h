#pragma once
// How subcommands plug into `mimic`: each src/app/cmd_<name>.cpp defines one add function that
// registers its CLI11 subcommand and returns the function that runs it. main() calls the
// runner of whichever subcommand was parsed.
//
// Exit codes: 0 success, 1 failure (bad data, I/O), 2 usage error. Runners print one line to
// stderr on failure ("mimic info: face.obj: triangle 3 uses vertex 9, ...").

#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace mimic::app {

enum ExitCode : int { kExitOk = 0, kExitFailure = 1, kExitUsage = 2 };

struct Command {
  CLI::App* sub = nullptr;
  std::function<int()> run;
};

using CommandList = std::vector<Command>;

// Prints "mimic <cmd>: <message>" to stderr and returns `code`.
int fail(const std::string& command, const std::string& message, int code = kExitFailure);

void addInfoCommand(CLI::App& app, CommandList& commands);
void addExportFaceCommand(CLI::App& app, CommandList& commands);
void addBulgeCommand(CLI::App& app, CommandList& commands);
void addFitCylinderCommand(CLI::App& app, CommandList& commands);
void addSnapshotCommand(CLI::App& app, CommandList& commands);
void addSceneCommand(CLI::App& app, CommandList& commands);
void addTransferCommand(CLI::App& app, CommandList& commands);
void addPoseCommand(CLI::App& app, CommandList& commands);
void addActionsCommand(CLI::App& app, CommandList& commands);
void addViewCommand(CLI::App& app, CommandList& commands);
void addBakeCommand(CLI::App& app, CommandList& commands);
void addHidCommand(CLI::App& app, CommandList& commands);
void addRenderCommand(CLI::App& app, CommandList& commands);

}  // namespace mimic::app
