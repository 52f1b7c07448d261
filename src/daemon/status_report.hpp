#pragma once
// The live per-stage table (`rangesift status`) and its JSON form (tests, the demo's summary).
#include <string>
#include <vector>

#include "config/config.hpp"
#include "daemon/pipeline.hpp"

namespace rangesift::daemon {

std::string format_table(const std::vector<StageView>& stages, const PipelineTotals& totals, const config::RuntimeParams& p,
                         std::uint64_t watchdog_pets);
std::string format_json(const std::vector<StageView>& stages, const PipelineTotals& totals, const config::RuntimeParams& p,
                        std::uint64_t watchdog_pets);

}  // namespace rangesift::daemon
