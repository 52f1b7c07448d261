// rangesift-tap-publisher: the daemon's iceoryx side, a child process of rangesiftd (started by IceoryxTapSink,
// never by hand). It registers with RouDi, publishes every sample the daemon writes into the shared region
// (shm_channel.hpp) on its service, and exits as soon as RouDi goes away (its socket is gone or belongs to a new
// RouDi), when RouDi stops it (SIGTERM) or when the daemon is gone. iceoryx 2.0 lets a process register once, so
// this process is what the daemon restarts to re-attach after a RouDi restart.
//   rangesift-tap-publisher --fd N --instance NAME --name RUNTIME_NAME --parent PID
// Exit status: 0 stopped (SIGTERM / daemon gone), 2 bad arguments or region, 3 RouDi went away.
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>

#include "base/clock.hpp"
#include "iceoryx_hoofs/log/logmanager.hpp"
#include "iceoryx_posh/popo/untyped_publisher.hpp"
#include "iceoryx_posh/runtime/posh_runtime.hpp"
#include "tap/roudi.hpp"
#include "tap/shm_channel.hpp"
#include "tap/tap_wire.hpp"

namespace {

using namespace rangesift;
using namespace rangesift::tap;

std::atomic<bool> g_stop{false};
void on_stop(int) { g_stop.store(true); }

iox::capro::IdString_t id_string(const std::string& s) { return {iox::cxx::TruncateToCapacity, s.c_str()}; }

std::unique_ptr<iox::popo::UntypedPublisher> make_publisher(const std::string& instance, const char* event) {
  iox::popo::PublisherOptions options;
  options.historyCapacity = 0;  // a late subscriber waits for the next frame; nothing is kept for it
  options.subscriberTooSlowPolicy = iox::popo::ConsumerTooSlowPolicy::DISCARD_OLDEST_DATA;
  return std::make_unique<iox::popo::UntypedPublisher>(
      iox::capro::ServiceDescription(id_string(kServiceName), id_string(instance), id_string(event)), options);
}

// The RouDi we registered with: its socket's inode. A restarted RouDi binds a new socket file.
ino_t roudi_socket_inode() {
  struct stat st {};
  return ::stat("/tmp/roudi", &st) == 0 ? st.st_ino : 0;
}

}  // namespace

int main(int argc, char** argv) {
  int fd = -1;
  long parent = 0;
  std::string instance, name;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--fd")) fd = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--instance")) instance = argv[i + 1];
    if (!std::strcmp(argv[i], "--name")) name = argv[i + 1];
    if (!std::strcmp(argv[i], "--parent")) parent = std::atol(argv[i + 1]);
  }
  if (fd < 0 || instance.empty() || name.empty() || parent <= 0) {
    std::fprintf(stderr, "rangesift-tap-publisher: started by rangesiftd only (--fd --instance --name --parent)\n");
    return 2;
  }
  // The daemon gone (even SIGKILLed): stop too. The parent check closes the race with an early death.
  ::prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (::getppid() != parent) return 0;
  // Below the daemon's pipeline, like the daemon's tap thread: no wake-up preemption, nice 5.
  const sched_param batch{};
  (void)::sched_setscheduler(0, SCHED_BATCH, &batch);
  (void)::setpriority(PRIO_PROCESS, 0, 5);
  struct sigaction sa {};
  sa.sa_handler = on_stop;
  ::sigaction(SIGTERM, &sa, nullptr);
  ::sigaction(SIGINT, &sa, nullptr);
  ::signal(SIGPIPE, SIG_IGN);

  auto region = shm::Region::map(fd);
  if (!region) {
    std::fprintf(stderr, "rangesift-tap-publisher: %s\n", region.error().message().c_str());
    return 2;
  }
  // Registering blocks (60 s, then aborts) if RouDi is absent: the daemon started us because it answered.
  const ino_t roudi = roudi_socket_inode();
  if (roudi == 0 || !roudi_present()) return 3;
  // iceoryx would print a line per failed loan (pool exhausted by slow subscribers): our counters say it.
  iox::log::LogManager::GetLogManager().SetDefaultLogLevel(iox::log::LogLevel::kFatal);
  iox::runtime::PoshRuntime::initRuntime(iox::RuntimeName_t(iox::cxx::TruncateToCapacity, name.c_str()));
  std::unique_ptr<iox::popo::UntypedPublisher> pubs[shm::kChannels];
  for (std::size_t c = 0; c < shm::kChannels; ++c) {
    pubs[c] = make_publisher(instance, shm::kChannelEvent[c]);
    region->skip_all(static_cast<shm::Channel>(c));  // what an earlier helper left is stale
  }
  auto& header = region->header();
  header.helper_pid.store(static_cast<std::uint32_t>(::getpid()));
  header.ready.store(1, std::memory_order_release);

  Nanos next_check = 0;
  int status = 0;
  while (!g_stop.load()) {
    const Nanos now = monotonic_ns();
    if (now >= next_check) {
      next_check = now + 200'000'000;
      if (::getppid() != parent) break;
      if (roudi_socket_inode() != roudi || !roudi_present()) {
        status = 3;
        break;
      }
    }
    const auto seen = region->doorbell();
    bool any = false;
    for (std::size_t c = 0; c < shm::kChannels; ++c) {
      const auto ch = static_cast<shm::Channel>(c);
      auto& state = region->channel(ch);
      auto& pub = *pubs[c];
      state.subscribers.store(pub.hasSubscribers() ? 1 : 0, std::memory_order_relaxed);
      for (auto s = region->peek(ch); !s.empty(); s = region->peek(ch)) {
        any = true;
        auto loan = pub.loan(static_cast<std::uint32_t>(s.size()), 8);
        if (loan.has_error()) {
          state.loan_failed.fetch_add(1, std::memory_order_relaxed);
        } else {
          std::memcpy(loan.value(), s.data(), s.size());
          pub.publish(loan.value());
          state.published.fetch_add(1, std::memory_order_relaxed);
        }
        region->pop(ch);
      }
    }
    if (!any) region->wait(seen, 100'000'000);
  }
  header.ready.store(0, std::memory_order_release);
  if (status == 0 && (roudi_socket_inode() != roudi || !roudi_present())) status = 3;  // nobody to say goodbye to
  if (status == 3) {
    // RouDi is gone: leaving it (PoshRuntime's destructor) would only wait for an answer. The kernel unmaps.
    std::_Exit(3);
  }
  // Leaving RouDi waits for its answer: if RouDi dies meanwhile that could take forever, so it is bounded
  // (SIGALRM's default action ends the process; RouDi's monitoring then cleans up after us).
  ::alarm(3);
  for (auto& p : pubs) p.reset();
  return status;  // the runtime's destructor tells RouDi we leave
}
