#include "bench/transport/harness.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <numeric>
#include <random>
#include <stdexcept>
#include <thread>

#include "base/perf_counter.hpp"
#include "base/pool.hpp"
#include "bench/transport/ring_link.hpp"
#include "bench/transport/socket_link.hpp"
#include "bench/transport/wire.hpp"
#ifdef RANGESIFT_BENCH_ICEORYX
#include "bench/transport/iox_link.hpp"
#endif

extern char** environ;

namespace rangesift::bench {

std::string_view to_string(Transport t) noexcept {
  switch (t) {
    case Transport::ring:
      return "ring";
    case Transport::iox:
      return "iceoryx";
    case Transport::tcp:
      return "tcp";
    case Transport::mcast:
      return "mcast";
    case Transport::mcast_mtu:
      return "mcast-mtu";
  }
  return "?";
}

bool parse_transport(std::string_view s, Transport& out) noexcept {
  for (Transport t : {Transport::ring, Transport::iox, Transport::tcp, Transport::mcast, Transport::mcast_mtu}) {
    if (s == to_string(t)) {
      out = t;
      return true;
    }
  }
  return false;
}

bool uses_processes(Transport t) noexcept { return t != Transport::ring; }

namespace {

enum class Role { producer, blur, receiver };

// Where one end of a hop is, as plain data (so it survives fork() and opens inside the thread/process).
struct EndSpec {
  bool present = false;
  std::vector<Ring*> rings;  // ring: one per destination (outbox) or the one to read (inbox)
  std::vector<int> fds;      // tcp: one socket per destination, or the one to read; mcast: the socket
  McastGroup group{};        // mcast outbox
  std::size_t chunk = 0;     // mcast datagram payload
  std::string topic;         // iceoryx
};

struct Component {
  Role role = Role::blur;
  int receiver_index = 0;
  EndSpec in;
  EndSpec out;
};

// Everything the links need that must outlive the components (rings, pool, sockets).
struct LinkStore {
  std::unique_ptr<FramePool> pool;
  std::vector<std::unique_ptr<Ring>> rings;
  std::vector<int> fds;
  ~LinkStore() {
    for (int fd : fds) ::close(fd);
  }
};

// A hop from one component to `n` destinations.
struct Hop {
  EndSpec out;
  std::vector<EndSpec> in;
};

Hop make_hop(Transport t, int n, int hop_index, int port_base, LinkStore& store) {
  Hop hop;
  hop.out.present = true;
  hop.in.resize(static_cast<std::size_t>(n));
  for (auto& e : hop.in) e.present = true;
  switch (t) {
    case Transport::ring:
      for (int i = 0; i < n; ++i) {
        store.rings.push_back(std::make_unique<Ring>(2));
        hop.out.rings.push_back(store.rings.back().get());
        hop.in[static_cast<std::size_t>(i)].rings.push_back(store.rings.back().get());
      }
      break;
    case Transport::tcp:
      for (int i = 0; i < n; ++i) {
        const TcpPair p = make_tcp_pair();
        store.fds.push_back(p.sender);
        store.fds.push_back(p.receiver);
        hop.out.fds.push_back(p.sender);
        hop.in[static_cast<std::size_t>(i)].fds.push_back(p.receiver);
      }
      break;
    case Transport::mcast:
    case Transport::mcast_mtu: {
      const std::size_t chunk = t == Transport::mcast ? kLargeChunk : kMtuChunk;
      hop.out.group = make_group(hop_index, port_base);
      hop.out.chunk = chunk;
      hop.out.fds.push_back(make_mcast_sender());
      store.fds.push_back(hop.out.fds.back());
      for (auto& e : hop.in) {
        e.fds.push_back(make_mcast_receiver(hop.out.group));  // every destination joins the one group
        store.fds.push_back(e.fds.back());
        e.chunk = chunk;
      }
      break;
    }
    case Transport::iox: {
#ifndef RANGESIFT_BENCH_ICEORYX
      throw std::runtime_error("this build has no iceoryx (RANGESIFT_WITH_ICEORYX=OFF)");
#endif
      hop.out.topic = "hop" + std::to_string(hop_index) + "_" + std::to_string(::getpid());
      for (auto& e : hop.in) e.topic = hop.out.topic;
      break;
    }
  }
  return hop;
}

std::unique_ptr<Inbox> open_inbox(Transport t, const EndSpec& e, FramePool* pool) {
  if (!e.present) return nullptr;
  switch (t) {
    case Transport::ring:
      return std::make_unique<RingInbox>(*pool, *e.rings.at(0));
    case Transport::tcp:
      return std::make_unique<TcpInbox>(e.fds.at(0));
    case Transport::mcast:
    case Transport::mcast_mtu:
      return std::make_unique<McastInbox>(e.fds.at(0), e.chunk);
    case Transport::iox:
#ifdef RANGESIFT_BENCH_ICEORYX
      return make_iox_inbox(e.topic);
#else
      break;
#endif
  }
  return nullptr;
}

std::unique_ptr<Outbox> open_outbox(Transport t, const EndSpec& e, FramePool* pool) {
  if (!e.present) return nullptr;
  switch (t) {
    case Transport::ring:
      return std::make_unique<RingOutbox>(*pool, e.rings);
    case Transport::tcp:
      return std::make_unique<TcpOutbox>(e.fds);
    case Transport::mcast:
    case Transport::mcast_mtu:
      return std::make_unique<McastOutbox>(e.fds.at(0), e.group, e.chunk);
    case Transport::iox:
#ifdef RANGESIFT_BENCH_ICEORYX
      return make_iox_outbox(e.topic);
#else
      break;
#endif
  }
  return nullptr;
}

std::vector<Component> build(const RunConfig& c, LinkStore& store) {
  std::mt19937 rng(static_cast<unsigned>(::getpid()) ^ static_cast<unsigned>(monotonic_ns()));
  const int port_base = 40000 + static_cast<int>(rng() % 20000);  // distinct per run: other users share the host
  std::vector<Component> comps;
  Component producer;
  producer.role = Role::producer;
  if (c.shape == Shape::linear) {
    std::vector<Hop> hops;
    for (int h = 0; h <= c.operators; ++h) hops.push_back(make_hop(c.transport, 1, h, port_base, store));
    producer.out = hops.front().out;
    comps.push_back(producer);
    for (int b = 0; b < c.operators; ++b) {
      Component blur;
      blur.in = hops.at(static_cast<std::size_t>(b)).in.at(0);
      blur.out = hops.at(static_cast<std::size_t>(b) + 1).out;
      comps.push_back(blur);
    }
    Component rx;
    rx.role = Role::receiver;
    rx.in = hops.back().in.at(0);
    comps.push_back(rx);
  } else {
    const Hop source = make_hop(c.transport, c.operators, 0, port_base, store);
    producer.out = source.out;
    comps.push_back(producer);
    for (int b = 0; b < c.operators; ++b) {
      const Hop to_rx = make_hop(c.transport, 1, b + 1, port_base, store);
      Component blur;
      blur.in = source.in.at(static_cast<std::size_t>(b));
      blur.out = to_rx.out;
      comps.push_back(blur);
      Component rx;
      rx.role = Role::receiver;
      rx.receiver_index = b;
      rx.in = to_rx.in.at(0);
      comps.push_back(rx);
    }
  }
  return comps;
}

// Opens the component's ends, waits until every component is connected, runs it.
void run_component(const Component& comp, const RunConfig& c, SharedBoard& shared, FramePool* pool, int slot,
                   int total) {
  Board& board = shared.board();
  const bool process = uses_processes(c.transport);
#ifdef RANGESIFT_BENCH_ICEORYX
  if (c.transport == Transport::iox) iox_init_runtime("rsbench_" + std::to_string(::getpid()));
#endif
  std::unique_ptr<Inbox> in = open_inbox(c.transport, comp.in, pool);
  std::unique_ptr<Outbox> out = open_outbox(c.transport, comp.out, pool);
  if ((comp.role != Role::producer && !in) || (comp.role != Role::receiver && !out)) {
    throw std::runtime_error("component without its link");
  }
#ifdef RANGESIFT_BENCH_ICEORYX
  if (c.transport == Transport::iox && out) {
    auto* pub = static_cast<IoxPublisher*>(out.get());
    const Nanos deadline = monotonic_ns() + 10'000'000'000;
    while (!pub->has_subscribers() && monotonic_ns() < deadline) sleep_until_ns(monotonic_ns() + 5'000'000);
  }
#endif
  board.ready.fetch_add(1);
  if (comp.role == Role::producer) {
    while (board.ready.load() < total) sleep_until_ns(monotonic_ns() + 1'000'000);
    // iceoryx: a subscriber's queue may attach a moment after hasSubscribers(); let discovery settle.
    if (c.transport == Transport::iox) sleep_until_ns(monotonic_ns() + 200'000'000);
    run_producer(*out, board, c.producer, slot, process);
  } else if (comp.role == Role::blur) {
    run_blur(*in, *out, c.ops_per_stage, board, slot, process);
  } else {
    run_receiver(*in, board, comp.receiver_index, shared.latencies(comp.receiver_index), c.producer.synchronous, slot,
                 process);
  }
}

Nanos percentile(std::vector<Nanos>& v, double q) {
  if (v.empty()) return 0;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace

RunResult run_pipeline(const RunConfig& config) {
  if (config.operators < 1 || config.operators > kMaxReceivers) throw std::invalid_argument("operators must be 1..8");
  SharedBoard shared(config.producer.frames);
  LinkStore store;
  const int n_comp = config.shape == Shape::linear ? config.operators + 2 : 2 * config.operators + 1;
  if (n_comp > kMaxComponents) throw std::invalid_argument("too many components");
  // Each hop's ring holds 2 frames, each component 1-2: 8 per component is ample and never the bottleneck.
  if (config.transport == Transport::ring) {
    store.pool = std::make_unique<FramePool>("bench", static_cast<std::uint32_t>(8 * n_comp), kMessageBytes);
  }
  const std::vector<Component> comps = build(config, store);
  const int total = static_cast<int>(comps.size());
  if (uses_processes(config.transport)) {
    std::vector<pid_t> pids;
    for (int i = 0; i < total; ++i) {
      const pid_t pid = ::fork();
      if (pid < 0) throw std::runtime_error("fork failed");
      if (pid == 0) {
        int rc = 0;
        try {
          run_component(comps[static_cast<std::size_t>(i)], config, shared, store.pool.get(), i, total);
        } catch (const std::exception& e) {
          std::fprintf(stderr, "bench_transport: component %d: %s\n", i, e.what());
          shared.board().stop.store(1);
          rc = 1;
        }
        ::_exit(rc);
      }
      pids.push_back(pid);
    }
    bool failed = false;
    for (pid_t pid : pids) {
      int status = 0;
      ::waitpid(pid, &status, 0);
      failed |= !WIFEXITED(status) || WEXITSTATUS(status) != 0;
    }
    if (failed)
      throw std::runtime_error(std::string("a component of the ") + std::string(to_string(config.transport)) +
                               " pipeline failed (see above)");
  } else {
    std::vector<std::thread> threads;
    for (int i = 0; i < total; ++i) {
      threads.emplace_back(
          [&, i] { run_component(comps[static_cast<std::size_t>(i)], config, shared, store.pool.get(), i, total); });
    }
    for (auto& t : threads) t.join();
  }

  Board& b = shared.board();
  RunResult r;
  r.config = config;
  r.produced = b.produced.load() + b.producer_drops.load();
  r.duration_s = static_cast<double>(b.t_last_ns.load() - b.t_first_ns.load()) / 1e9;
  const int receivers = config.shape == Shape::linear ? 1 : config.operators;
  std::vector<Nanos> all;
  double received = 0;
  for (int k = 0; k < receivers; ++k) {
    received += static_cast<double>(b.receivers[k].received.load());
    auto lat = shared.latencies(k);
    all.insert(all.end(), lat.begin(), lat.begin() + static_cast<std::ptrdiff_t>(b.receivers[k].samples.load()));
  }
  r.received_per_receiver = received / receivers;
  r.dropped_per_receiver = static_cast<double>(r.produced) - r.received_per_receiver;
  // Frames per second at the receiver over the producer's run: 1 frame per period when nothing is lost.
  const double span =
      config.producer.synchronous ? r.duration_s : static_cast<double>(r.produced) / config.producer.fps;
  r.fps = span > 0 ? r.received_per_receiver / span : 0;
  if (!all.empty()) {
    r.mean_ns = std::accumulate(all.begin(), all.end(), Nanos{0}) / static_cast<Nanos>(all.size());
    r.max_ns = *std::max_element(all.begin(), all.end());
    r.p99_ns = percentile(all, 0.99);
    r.p50_ns = percentile(all, 0.50);
  }
  Nanos cpu = 0;
  for (int i = 0; i < total; ++i) cpu += b.components[i].cpu_ns.load();
  r.cpu_percent = r.duration_s > 0 ? 100.0 * static_cast<double>(cpu) / 1e9 / r.duration_s : 0;
  r.cpu_ms_per_frame = r.produced ? static_cast<double>(cpu) / 1e6 / static_cast<double>(r.produced) : 0;
  return r;
}

StandaloneResult run_standalone(int ops, std::uint64_t frames) {
  const auto& image = test_image();
  std::vector<std::byte> a(kPixelBytes), out(kPixelBytes), scratch(kPixelBytes);
  std::vector<Nanos> lat;
  lat.reserve(frames);
  const Nanos cpu0 = rusage_cpu_ns(false);
  for (std::uint64_t i = 0; i < frames; ++i) {
    const Nanos t0 = monotonic_ns();
    std::memcpy(a.data(), image.data(), kPixelBytes);  // the producer's copy, as in the pipeline
    blur_ops(a.data(), out.data(), scratch.data(), ops);
    lat.push_back(monotonic_ns() - t0);
  }
  const Nanos cpu = rusage_cpu_ns(false) - cpu0;
  StandaloneResult r;
  r.mean_ns = std::accumulate(lat.begin(), lat.end(), Nanos{0}) / static_cast<Nanos>(lat.size());
  r.max_ns = *std::max_element(lat.begin(), lat.end());
  r.p99_ns = percentile(lat, 0.99);
  r.p50_ns = percentile(lat, 0.50);
  r.cpu_ms_per_frame = static_cast<double>(cpu) / 1e6 / static_cast<double>(frames);
  return r;
}

RoudiGuard::RoudiGuard(const std::string& work_dir) {
  // A RouDi already running (another user, a tap test) is shared; we start ours only if none answers.
  if (::system("pgrep -x iox-roudi > /dev/null 2>&1") == 0) return;
  const std::string config = work_dir + "/roudi_bench.toml";
  {
    std::ofstream f(config);
    f << "[general]\nversion = 1\n\n[[segment]]\n\n[[segment.mempool]]\nsize = 128\ncount = 1000\n\n"
         "[[segment.mempool]]\nsize = 16384\ncount = 100\n\n"
         "[[segment.mempool]]\nsize = 262144\ncount = 128\n";
  }
  const std::string log = work_dir + "/roudi_bench.log";
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  // Monitoring off: benchmark children _exit() without deregistering, which is not a crash worth reporting.
  std::string a0 = "iox-roudi", a1 = "-c", a3 = "-l", a4 = "warning", a5 = "-m", a6 = "off";
  std::string a2 = config;
  char* argv[] = {a0.data(), a1.data(), a2.data(), a3.data(), a4.data(), a5.data(), a6.data(), nullptr};
  pid_t pid = -1;
  const int rc = posix_spawnp(&pid, "iox-roudi", &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::runtime_error("cannot start iox-roudi (is the iceoryx package installed?)");
  pid_ = pid;
  sleep_until_ns(monotonic_ns() + 1'500'000'000);  // RouDi creates its shared memory segments
  int status = 0;
  if (::waitpid(pid_, &status, WNOHANG) == pid_) {
    pid_ = -1;
    throw std::runtime_error("iox-roudi exited at start-up; see " + log);
  }
}

RoudiGuard::~RoudiGuard() {
  if (pid_ <= 0) return;
  ::kill(pid_, SIGTERM);
  int status = 0;
  ::waitpid(pid_, &status, 0);
}

}  // namespace rangesift::bench
