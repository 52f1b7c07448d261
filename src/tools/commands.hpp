#pragma once
// Verb registration. Each verb adds a subcommand whose callback runs the verb and stores its exit status.
#include <CLI/CLI.hpp>

namespace rangesift::tools {

// One line per verb; each is defined in its own <verb>_command.cpp.
void register_all(CLI::App& app, int& exit_code);

}  // namespace rangesift::tools
