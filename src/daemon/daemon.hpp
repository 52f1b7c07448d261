#pragma once
// rangesiftd's life cycle: load config, build the pipeline, start, READY=1, supervise (watchdog, status socket,
// signals), STOPPING=1, drain, exit. Exit codes: 0 clean stop, 1 start-up failure, 2 bad configuration.
#include <string>

namespace rangesift::daemon {

int run(const std::string& config_path);

}  // namespace rangesift::daemon
