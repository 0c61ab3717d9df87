#include <fmt/core.h>

#include <exception>
#include <string>

#include "apps/commands.h"
#include "core/error.h"

int main(int argc, char** argv) {
  CLI::App app{"rlsf: constrained reinforcement learning with a cost learnt from safety feedback"};
  app.set_version_flag("--version",
                       std::string("rlsf ") + RLSF_VERSION + " (" + RLSF_BUILD_OPTIONS + ")");
  app.require_subcommand(1);
  rlsf::apps::Action action;
  rlsf::apps::AddSolversCommands(app, action);
  rlsf::apps::AddEnvsCommands(app, action);
  rlsf::apps::AddCostCommands(app, action);
  rlsf::apps::AddRenderCommands(app, action);
  rlsf::apps::AddTrainCommands(app, action);
  rlsf::apps::AddTheoryCommands(app, action);
  rlsf::apps::AddExportCommands(app, action);
  rlsf::apps::AddSweepCommands(app, action);
  rlsf::apps::AddLabelCommands(app, action);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    return action ? action() : 0;
  } catch (const rlsf::InputError& e) {
    fmt::print(stderr, "rlsf: error: {}\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "rlsf: failed: {}\n", e.what());
    return 1;
  }
}
