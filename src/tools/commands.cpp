#include "tools/commands.hpp"

namespace rangesift::tools {

// Verb registrations: add `void register_<verb>(CLI::App&, int&);` and its call below (one line each).
void register_version_info(CLI::App& app, int& exit_code);
void register_db(CLI::App& app, int& exit_code);
void register_match(CLI::App& app, int& exit_code);

void register_all(CLI::App& app, int& exit_code) {
  register_version_info(app, exit_code);
  register_db(app, exit_code);
  register_match(app, exit_code);
}

}  // namespace rangesift::tools
