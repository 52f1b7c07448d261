#include "tools/commands.hpp"

namespace rangesift::tools {

// Verb registrations, one line each: declare `void register_<verb>(CLI::App&, int&);` and list it in kVerbs.
void register_version_info(CLI::App& app, int& exit_code);
void register_camera(CLI::App& app, int& exit_code);
void register_config(CLI::App& app, int& exit_code);
void register_db(CLI::App& app, int& exit_code);
void register_demo(CLI::App& app, int& exit_code);
void register_dds(CLI::App& app, int& exit_code);
void register_listen(CLI::App& app, int& exit_code);
void register_match(CLI::App& app, int& exit_code);
void register_play(CLI::App& app, int& exit_code);
void register_segment(CLI::App& app, int& exit_code);
void register_sift(CLI::App& app, int& exit_code);
void register_status(CLI::App& app, int& exit_code);
void register_worker(CLI::App& app, int& exit_code);
#if RANGESIFT_WITH_IMGCODECS
void register_export(CLI::App& app, int& exit_code);
void register_import(CLI::App& app, int& exit_code);
#endif
#if RANGESIFT_WITH_ICEORYX
void register_record(CLI::App& app, int& exit_code);
#if RANGESIFT_WITH_IMGCODECS
void register_monitor(CLI::App& app, int& exit_code);
#endif
#endif

namespace {
using Register = void (*)(CLI::App&, int&);
constexpr Register kVerbs[] = {
    register_version_info, register_camera, register_config, register_db,     register_dds, register_demo,
#if RANGESIFT_WITH_IMGCODECS  // image files: export/import PNG
    register_export,       register_import,
#endif
    register_listen,       register_match,
#if RANGESIFT_WITH_ICEORYX && RANGESIFT_WITH_IMGCODECS  // monitor reads the taps and writes PNG snapshots
    register_monitor,
#endif
    register_play,
#if RANGESIFT_WITH_ICEORYX  // record attaches to the daemon's taps
    register_record,
#endif
    register_segment,      register_sift,   register_status, register_worker,
};
}  // namespace

void register_all(CLI::App& app, int& exit_code) {
  for (Register r : kVerbs) r(app, exit_code);
}

}  // namespace rangesift::tools
