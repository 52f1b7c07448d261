#pragma once
// Pure transport rows of bench_dds: dds::SegmentSample ping-pong with an echo process over Cyclone DDS UDP on
// loopback, no rangesift work in between, beside issue 12's reference (a 230 KB sample ≈ 0.3–0.4 ms median over UDP;
// heavy drops as fast as possible unless tuned). Sizes: our rescaled segment (140x112) and the reference's 230 400 B
// (480x480); Cyclone's default socket buffers vs tuned ones; with `shm`, also Cyclone's iceoryx shared memory, the
// SegmentSample serialised into a chunk and a fixed-size 230 400 B sample loaned (loaned.hpp); docs in
// bench/results/dds.md.

namespace rangesift::bench {

struct TransportOptions {
  int round_trips = 500;  // sequential, one in flight, per size and configuration
  int burst = 1000;       // written back to back, per size and configuration
  bool shm = false;  // also Cyclone's iceoryx shared memory: needs a RouDi running (run_transport does not start one)
};

// Forks the echo processes, so it must run before this process creates any DDS entity or thread (Cyclone delivers
// inside one process without UDP). Needs loopback up in the current network namespace. Prints its table; returns 0
// when every row got answers, 1 otherwise.
int run_transport(const TransportOptions& options);

}  // namespace rangesift::bench
