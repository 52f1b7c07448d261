#include "daemon/watchdog.hpp"

#include <gtest/gtest.h>

namespace rangesift::daemon {
namespace {

StageView stage(const char* name, Nanos age_ns) {
  StageView v;
  v.name = name;
  v.age_ns = age_ns;
  return v;
}

WatchdogOptions options() {
  WatchdogOptions o;
  o.stall_ns = 300'000'000;
  o.limit_ns = 700'000'000;
  return o;
}

TEST(Watchdog, PetsWhileEveryHeartbeatIsFresh) {
  const Verdict v = judge({stage("colour", 10'000'000), stage("sift-0", 1'000'000)}, options());
  EXPECT_TRUE(v.pet);
  EXPECT_TRUE(v.stalled.empty());
}

TEST(Watchdog, AStallIsReportedButPettingGoesOnUntilTheLimit) {
  const Verdict v = judge({stage("colour", 500'000'000), stage("range", 1'000'000)}, options());
  EXPECT_TRUE(v.pet);
  ASSERT_EQ(v.stalled.size(), 1u);
  EXPECT_EQ(v.stalled[0], "colour (0.5 s)");
  EXPECT_NE(status_line({stage("colour", 500'000'000)}, v, 3).find("stalled, recovering: colour"), std::string::npos);
}

TEST(Watchdog, PastTheLimitPettingStops) {
  const Verdict v = judge({stage("colour", 800'000'000), stage("segment", 1'000'000)}, options());
  EXPECT_FALSE(v.pet);
  EXPECT_NE(status_line({stage("colour", 800'000'000)}, v, 3).find("stalled past limit"), std::string::npos);
}

TEST(Watchdog, AStageThatNeverRanIsNotAStall) {
  // Start-up is supervised separately (startup_timeout_ms).
  EXPECT_TRUE(judge({stage("colour", -1)}, options()).pet);
}

}  // namespace
}  // namespace rangesift::daemon
