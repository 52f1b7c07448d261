#include "base/thread.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

#include <string>

#include "base/posix.hpp"

namespace rangesift {

Status set_current_thread_name(std::string_view name) {
  const std::string truncated(name.substr(0, 15));
  const int rc = pthread_setname_np(pthread_self(), truncated.c_str());
  if (rc != 0) return fail(Errc::io, "pthread_setname_np(" + truncated + ")", rc);
  return {};
}

Status pin_current_thread(const std::vector<int>& cpus) {
  if (cpus.empty()) return {};
  const long online = sysconf(_SC_NPROCESSORS_CONF);
  cpu_set_t set;
  CPU_ZERO(&set);
  for (int cpu : cpus) {
    if (cpu < 0 || cpu >= CPU_SETSIZE || (online > 0 && cpu >= online)) {
      return fail(Errc::invalid_argument, "pin to CPU " + std::to_string(cpu) + ": no such CPU (this machine has " +
                                              std::to_string(online) + ")");
    }
    CPU_SET(cpu, &set);
  }
  const int rc = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
  if (rc != 0) return fail(Errc::io, "pthread_setaffinity_np", rc);
  return {};
}

Status set_current_thread_fifo(int priority) {
  if (priority < 0 || priority > 99) {
    return fail(Errc::invalid_argument, "SCHED_FIFO priority " + std::to_string(priority) + " out of range 0..99");
  }
  sched_param param{};
  param.sched_priority = priority;
  const int policy = priority == 0 ? SCHED_OTHER : SCHED_FIFO;
  const int rc = pthread_setschedparam(pthread_self(), policy, &param);
  if (rc != 0) return fail(Errc::io, "SCHED_FIFO priority " + std::to_string(priority), rc);
  return {};
}

Status lock_all_memory() {
  auto r = posix_call("mlockall", [] { return ::mlockall(MCL_CURRENT | MCL_FUTURE); });
  if (!r) return std::unexpected(r.error());
  return {};
}

}  // namespace rangesift
