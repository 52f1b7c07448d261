#include "base/perf_counter.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace rangesift {
namespace {

TEST(Percentiles, OfKnownValues) {
  std::vector<Nanos> v(101);
  for (int i = 0; i <= 100; ++i) v[static_cast<std::size_t>(i)] = 100 - i;  // 100..0, unsorted order
  const Percentiles p = percentiles(v.data(), static_cast<std::uint32_t>(v.size()));
  EXPECT_EQ(p.p50, 50);
  EXPECT_EQ(p.p99, 99);
  EXPECT_EQ(p.max, 100);
  EXPECT_EQ(p.samples, 101u);
}

TEST(Percentiles, Empty) {
  const Percentiles p = percentiles(nullptr, 0);
  EXPECT_EQ(p.samples, 0u);
  EXPECT_EQ(p.max, 0);
}

TEST(PerfCounter, RecordsWorkPeriodAndHeartbeat) {
  PerfCounter c;
  for (int i = 0; i < 10; ++i) c.record(1000 * (i + 1), 1000 * (i + 1) + 100 + i);
  c.add_drops(3);
  const PerfSnapshot s = c.snapshot();
  EXPECT_EQ(s.cycles, 10u);
  EXPECT_EQ(s.drops, 3u);
  EXPECT_EQ(s.work.max, 109);
  EXPECT_EQ(s.period.p50, 1000);
  EXPECT_EQ(s.period.samples, 9u);  // the first cycle has no period
  EXPECT_DOUBLE_EQ(s.fps, 1e6);
  EXPECT_EQ(s.last_cycle_end_ns, 10 * 1000 + 109);
}

TEST(PerfCounter, WindowSlides) {
  PerfCounter c;
  const std::uint32_t n = PerfCounter::kWindow * 2;
  for (std::uint32_t i = 0; i < n; ++i) c.record(i * 10, i * 10 + (i < PerfCounter::kWindow ? 1000 : 1));
  const PerfSnapshot s = c.snapshot();
  EXPECT_EQ(s.work.samples, PerfCounter::kWindow);
  EXPECT_EQ(s.work.max, 1);  // the slow first half has slid out
}

}  // namespace
}  // namespace rangesift
