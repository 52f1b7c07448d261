#include "base/log.hpp"

#include <gtest/gtest.h>

namespace rangesift::log {
namespace {

TEST(LogLevels, DefaultIsInfo) {
  EXPECT_EQ(level_for("", "sift"), Level::info);
  EXPECT_EQ(level_for("garbage", "sift"), Level::info);
}

TEST(LogLevels, GlobalAndPerCategory) {
  EXPECT_EQ(level_for("warning", "sift"), Level::warning);
  EXPECT_EQ(level_for("warning,sift=debug", "sift"), Level::debug);
  EXPECT_EQ(level_for("warning,sift=debug", "camera"), Level::warning);
  EXPECT_EQ(level_for("camera=err,notice", "camera"), Level::err);
  EXPECT_EQ(level_for("camera=err,notice", "fusion"), Level::notice);
}

TEST(RateLimit, AllowsBurstPerPeriodAndCountsSuppressed) {
  RateLimit limit(1000, 2);
  EXPECT_TRUE(limit.allow(0));
  EXPECT_TRUE(limit.allow(10));
  EXPECT_FALSE(limit.allow(20));
  EXPECT_FALSE(limit.allow(30));
  EXPECT_FALSE(limit.allow(999));
  EXPECT_TRUE(limit.allow(1000));  // new window
  EXPECT_EQ(limit.suppressed(), 3u);
  EXPECT_TRUE(limit.allow(1001));
  EXPECT_EQ(limit.suppressed(), 0u);
}

TEST(Log, WriteDoesNotCrashOnLongLines) {
  std::string big(5000, 'x');
  write(Level::debug, "test", "%s", big.c_str());
  SUCCEED();
}

}  // namespace
}  // namespace rangesift::log
