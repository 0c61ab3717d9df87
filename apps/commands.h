#pragma once
// The `rlsf` command line. Each command group lives in its own file and adds its subcommands to
// the app; a subcommand's parse callback stores the action that main() runs once parsing is done.
// This is the only place in the library that parses flags.

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

namespace rlsf::apps {

using Action = std::function<int()>;

// For unsigned flags (seeds): CLI11 converts "-1" to 2^64 - 1 without a word; this refuses a
// leading minus.
inline const CLI::Validator NotNegative(
    [](const std::string& value) -> std::string {
      if (!value.empty() && value.front() == '-') {
        return "got '" + value + "', expected a non-negative integer";
      }
      return "";
    },
    "NOT NEGATIVE");

void AddSolversCommands(CLI::App& app, Action& action);
void AddEnvsCommands(CLI::App& app, Action& action);
void AddCostCommands(CLI::App& app, Action& action);
void AddRenderCommands(CLI::App& app, Action& action);
void AddTrainCommands(CLI::App& app, Action& action);
void AddTheoryCommands(CLI::App& app, Action& action);
void AddExportCommands(CLI::App& app, Action& action);
void AddSweepCommands(CLI::App& app, Action& action);
void AddLabelCommands(CLI::App& app, Action& action);

// rlsf train with `feedback.evaluator: web` (label_commands.cpp): runs `train` with the labelling
// page's wait registered (web/web_feedback.h); a stop while the page waits for labels is an
// interruption like a stop between iterations (a message naming `out`, exit code 130). Without
// cpp-httplib nothing is registered and feedback.evaluator web is refused by name.
int WithWebFeedback(const std::function<bool()>& stop_requested, const std::string& out,
                    const std::function<int()>& train);

}  // namespace rlsf::apps
