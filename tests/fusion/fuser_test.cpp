// Fuser: pairing rule (thesis 8.1.1), gap limit, counters, and frames that are shared (PooledBuffer) or copied.
#include "fusion/fuser.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "base/pool.hpp"

namespace rangesift::fusion {
namespace {

struct Plain {
  int id = 0;
  Nanos t = 0;
};

using Fz = Fuser<Plain>;

TEST(Fuser, WaitsForBothStreams) {
  Fz f(FuserOptions{});
  EXPECT_FALSE(f.process(Stream::colour, {1, 0}, 0));
  EXPECT_FALSE(f.process(Stream::colour, {2, 10}, 10));
  auto p = f.process(Stream::range, {100, 12}, 12);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->colour.id, 2);
  EXPECT_EQ(p->range.id, 100);
  EXPECT_EQ(p->gap_ns, 2);
  EXPECT_EQ(f.stats().published, 1u);
}

TEST(Fuser, PicksSmallestGapAmongHeldFrames) {
  Fz f(FuserOptions{});
  f.process(Stream::range, {100, 0}, 0);
  f.process(Stream::range, {101, 33}, 33);
  f.process(Stream::colour, {1, 5}, 5);  // held: C1@5, R100@0, R101@33 -> (C1,R100), gap 5
  // That first output happened at C1's arrival. Now fresh frames on both streams again.
  f.process(Stream::colour, {2, 40}, 40);
  auto p = f.process(Stream::range, {102, 66}, 66);  // held C1@5 C2@40, R101@33 R102@66
  ASSERT_TRUE(p);
  EXPECT_EQ(p->colour.id, 2);
  EXPECT_EQ(p->range.id, 101);  // |40-33| = 7 beats |40-66| = 26 and |5-33| = 28
  EXPECT_EQ(p->gap_ns, 7);
}

TEST(Fuser, NeverPublishesTheSamePairTwice) {
  Fz f(FuserOptions{});
  f.process(Stream::colour, {1, 100}, 100);
  auto first = f.process(Stream::range, {10, 100}, 100);
  ASSERT_TRUE(first);
  // New frames far from each other: the old pair (gap 0) must not come out again.
  f.process(Stream::colour, {2, 1000}, 1000);
  auto second = f.process(Stream::range, {11, 5000}, 5000);
  ASSERT_TRUE(second);
  EXPECT_FALSE(second->colour.id == 1 && second->range.id == 10);
  EXPECT_EQ(second->colour.id, 2);  // (C2,R10) gap 900 is the best new pair
  EXPECT_EQ(second->range.id, 10);
}

TEST(Fuser, MaxGapRejectsAndCounts) {
  Fz f(FuserOptions{.max_gap_ns = 10});
  f.process(Stream::colour, {1, 0}, 0);
  EXPECT_FALSE(f.process(Stream::range, {10, 50}, 50));
  EXPECT_EQ(f.stats().rejected_gap, 1u);
  EXPECT_EQ(f.stats().published, 0u);
  f.process(Stream::colour, {2, 55}, 55);
  auto p = f.process(Stream::range, {11, 58}, 58);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->gap_ns, 3);
}

TEST(Fuser, DyingCameraShowsAsUnpaired) {
  Fz f(FuserOptions{});
  f.process(Stream::range, {10, 0}, 0);
  for (int i = 0; i < 20; ++i) f.process(Stream::colour, {i, i * 33}, i * 33);
  // One colour frame paired with the only range frame; the rest were evicted unpaired (2 still held).
  EXPECT_EQ(f.stats().published, 1u);
  EXPECT_EQ(f.stats().colour_in, 20u);
  EXPECT_EQ(f.stats().colour_paired + f.stats().colour_unpaired + f.pending(Stream::colour), 20u);
  EXPECT_GE(f.stats().colour_unpaired, 17u);
  EXPECT_EQ(f.stats().range_unpaired, 0u);
}

TEST(Fuser, PooledBufferIsSharedNotStolen) {
  FramePool pool("fuser-test", 8, 64);
  Fuser<PooledBuffer> f(FuserOptions{});
  auto c = PooledBuffer::acquire(pool);
  auto r = PooledBuffer::acquire(pool);
  ASSERT_TRUE(c && r);
  const auto ci = c->index();
  const auto ri = r->index();
  f.process(Stream::colour, std::move(*c), 0);
  auto p = f.process(Stream::range, std::move(*r), 1);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->colour.index(), ci);
  EXPECT_EQ(p->range.index(), ri);
  // Held by the fuser and by the pair.
  EXPECT_EQ(pool.references(ci), 2u);
  EXPECT_EQ(pool.references(ri), 2u);
  p.reset();
  EXPECT_EQ(pool.references(ci), 1u);
  f.reset();
  EXPECT_EQ(pool.available(), 8u);  // everything back in the pool
}

TEST(Fuser, PooledBufferEvictionReturnsBuffers) {
  FramePool pool("fuser-test2", 8, 64);
  Fuser<PooledBuffer> f(FuserOptions{});
  for (int i = 0; i < 50; ++i) {
    auto b = PooledBuffer::acquire(pool);
    ASSERT_TRUE(b) << "pool leaked at frame " << i;
    auto p = f.process(i % 3 == 0 ? Stream::range : Stream::colour, std::move(*b), i * 10);
  }
  EXPECT_LE(8u - pool.available(), 4u);  // at most 2 held per stream
}

// Property test: random arrival jitter, random stream order.
TEST(FuserProperty, MinimalGapNoRepeatsCountersAddUp) {
  for (std::uint32_t seed = 1; seed <= 50; ++seed) {
    std::mt19937 rng(seed);
    std::uniform_int_distribution<Nanos> jitter(0, 8'000'000);
    std::uniform_int_distribution<Nanos> gap_limit(0, 1);
    const Nanos max_gap = gap_limit(rng) ? 12'000'000 : 0;
    Fz f(FuserOptions{.max_gap_ns = max_gap});
    // Reference model of the held frames: (id, t), newest first; which ids were published together.
    // A fixed two-slot model (a std::vector here trips a GCC 12 -Wnull-dereference false positive).
    struct Held2 {
      std::array<Plain, 2> f{};
      std::size_t n = 0;
      void push(const Plain& p) {
        f[1] = f[0];
        f[0] = p;
        n = std::min<std::size_t>(n + 1, 2);
      }
    };
    Held2 held_c, held_r;
    std::set<std::pair<int, int>> seen;
    bool fresh_c = false, fresh_r = false;
    Nanos tc = 0, tr = 5'000'000;
    int next_id = 1;
    std::uint64_t published = 0, rejected = 0;
    for (int step = 0; step < 400; ++step) {
      const bool colour = std::bernoulli_distribution(0.5)(rng);
      Nanos& t = colour ? tc : tr;
      t += (colour ? 33'000'000 : 40'000'000) + jitter(rng) - 4'000'000;
      Plain fr{next_id++, t};
      auto& held = colour ? held_c : held_r;
      held.push(fr);
      (colour ? fresh_c : fresh_r) = true;
      auto p = f.process(colour ? Stream::colour : Stream::range, fr, t);
      if (fresh_c && fresh_r) {
        fresh_c = fresh_r = false;
        // Brute-force the best new pair.
        Nanos best = -1;
        for (std::size_t ci = 0; ci < held_c.n; ++ci) {
          for (std::size_t ri = 0; ri < held_r.n; ++ri) {
            const Plain& c = held_c.f[ci];
            const Plain& r = held_r.f[ri];
            if (seen.count({c.id, r.id})) continue;
            const Nanos g = std::llabs(c.t - r.t);
            if (best < 0 || g < best) best = g;
          }
        }
        ASSERT_GE(best, 0);
        if (max_gap > 0 && best > max_gap) {
          EXPECT_FALSE(p) << "seed " << seed << " step " << step;
          ++rejected;
        } else {
          ASSERT_TRUE(p) << "seed " << seed << " step " << step;
          EXPECT_EQ(p->gap_ns, best);
          EXPECT_EQ(p->gap_ns, std::llabs(p->colour.t - p->range.t));
          EXPECT_TRUE(seen.insert({p->colour.id, p->range.id}).second) << "pair published twice";
          ++published;
        }
      } else {
        EXPECT_FALSE(p);
      }
    }
    const auto& s = f.stats();
    EXPECT_EQ(s.published, published);
    EXPECT_EQ(s.rejected_gap, rejected);
    EXPECT_EQ(s.colour_in + s.range_in, 400u);
    EXPECT_EQ(s.colour_in, s.colour_paired + s.colour_unpaired + f.pending(Stream::colour));
    EXPECT_EQ(s.range_in, s.range_paired + s.range_unpaired + f.pending(Stream::range));
    EXPECT_FALSE(to_string(s).empty());
  }
}

}  // namespace
}  // namespace rangesift::fusion
