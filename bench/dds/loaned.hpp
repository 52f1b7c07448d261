#pragma once
// The `shm-loan` transport row of bench_dds --transport --shm: issue 12's 230 400 B reference sample over Cyclone's
// iceoryx shared memory as its zero-copy path is meant to be used: a fixed-size type (idl/Blob.idl) whose samples
// the writer loans from RouDi's mempool (dds_loan_sample) and the reader takes as loans, nothing serialised. The
// pinger copies its payload into each loan, the echo copies the ping's payload into its pong's loan: one copy of the
// data per direction, as a producer filling a buffer would make.
#include "config/config.hpp"
#include "forked.hpp"
#include "transport.hpp"

namespace rangesift::bench {

// Cyclone on lo, domain `domain_id`, with its iceoryx shared memory on (needs a running RouDi).
config::DdsSection shared_memory_on_lo(int domain_id);

}  // namespace rangesift::bench

namespace rangesift::bench::loaned {

inline constexpr int kDomain = 46;  // its own domain: one Cyclone configuration per domain and process
// The echo process's body: answers every ping but the kCountOnly ones with a pong (the same payload and the count
// of kCountOnly pings taken so far), until stop_requested().
int echo(const config::DdsSection& s);
// Tells `echo` to go, then the round trips and the burst; prints one table row. False on any failure (said why).
bool run_row(const config::DdsSection& s, const Forked& echo, const TransportOptions& options);

}  // namespace rangesift::bench::loaned
