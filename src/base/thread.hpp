#pragma once
// Real-time thread set-up. Each call returns an Error when the system refuses (no privilege, no such CPU),
// so the daemon can log one warning and run without it.
#include <string_view>
#include <vector>

#include "base/error.hpp"

namespace rangesift {

// Linux limits names to 15 characters; longer names are truncated, not refused.
Status set_current_thread_name(std::string_view name);
// Pins the calling thread to `cpus` (an empty list means "leave as is").
Status pin_current_thread(const std::vector<int>& cpus);
// SCHED_FIFO at `priority` (1..99); 0 means SCHED_OTHER.
Status set_current_thread_fifo(int priority);
// mlockall(MCL_CURRENT | MCL_FUTURE): no page faults on the frame path once warmed up.
Status lock_all_memory();

}  // namespace rangesift
