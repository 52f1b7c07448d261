// `rangesift build-info`: what this binary was built with (SIMD targets, optional parts).
#include <cstdio>

#include "tools/commands.hpp"

namespace rangesift::tools {

void register_version_info(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("build-info", "print how this binary was built");
  cmd->callback([&exit_code] {
    std::printf("rangesift %s\n", RANGESIFT_VERSION);
    std::printf("compiler: %s\n", __VERSION__);
#if defined(__aarch64__)
    std::printf("arch: aarch64\n");
#elif defined(__x86_64__)
    std::printf("arch: x86_64\n");
#endif
    exit_code = 0;
  });
}

}  // namespace rangesift::tools
