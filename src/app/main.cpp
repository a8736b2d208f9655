// mimic: facial animation with expressive wrinkles. A thin front end: parse the command line,
// run one subcommand from the core library.
#include <cstdio>
#include <iostream>

#include "command.h"

namespace mimic::app {

int fail(const std::string& command, const std::string& message, int code) {
  std::cerr << "mimic " << command << ": " << message << '\n';
  return code;
}

}  // namespace mimic::app

int main(int argc, char** argv) {
  using namespace mimic::app;
  CLI::App app{"Mimic: facial animation with expressive wrinkles (Viaud & Yahia 1992)", "mimic"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "mimic 0.1.0");
  CommandList commands;
  // MIMIC_COMMANDS (each subcommand registers itself here)
  addViewCommand(app, commands);
  addBakeCommand(app, commands);
  addHidCommand(app, commands);
  addRenderCommand(app, commands);
  addSceneCommand(app, commands);
  addTransferCommand(app, commands);
  addPoseCommand(app, commands);
  addActionsCommand(app, commands);
  addSnapshotCommand(app, commands);
  addFitCylinderCommand(app, commands);
  addBulgeCommand(app, commands);
  addInfoCommand(app, commands);
  addExportFaceCommand(app, commands);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitUsage;
  }
  for (const Command& c : commands)
    if (c.sub->parsed()) {
      try {
        return c.run();
      } catch (const std::exception& e) {
        return fail(c.sub->get_name(), std::string("internal error: ") + e.what());
      }
    }
  return kExitUsage;
}
