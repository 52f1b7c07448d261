#include "tools/commands.hpp"

namespace rangesift::tools {

// Verb registrations: add `void register_<verb>(CLI::App&, int&);` and its call below (one line each).
void register_version_info(CLI::App& app, int& exit_code);
void register_config(CLI::App& app, int& exit_code);
void register_status(CLI::App& app, int& exit_code);
void register_listen(CLI::App& app, int& exit_code);
void register_demo(CLI::App& app, int& exit_code);
void register_camera(CLI::App& app, int& exit_code);
void register_play(CLI::App& app, int& exit_code);
void register_export(CLI::App& app, int& exit_code);
void register_import(CLI::App& app, int& exit_code);

void register_all(CLI::App& app, int& exit_code) {
  register_version_info(app, exit_code);
  register_config(app, exit_code);
  register_status(app, exit_code);
  register_listen(app, exit_code);
  register_demo(app, exit_code);
  register_camera(app, exit_code);
  register_play(app, exit_code);
#if RANGESIFT_WITH_IMGCODECS
  register_export(app, exit_code);
  register_import(app, exit_code);
#endif
}

}  // namespace rangesift::tools
