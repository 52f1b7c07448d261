#include "segment/calibration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace rangesift::segment {
namespace {

PinholeIntrinsics k640() { return {525, 525, 319.5, 239.5, 640, 480}; }
constexpr std::array<double, 9> kIdentity{1, 0, 0, 0, 1, 0, 0, 0, 1};

TEST(Calibration, ColocatedAlwaysValid) {
  auto c = make_colocated();
  ASSERT_TRUE(c);
  EXPECT_TRUE(validate(*c, {1296, 964}, {176, 144}));
}

TEST(Calibration, LinearRejectsNonPositiveAndNaN) {
  EXPECT_TRUE(make_linear(7.36, 6.69, 0, 0));
  auto neg = make_linear(-1, 1, 0, 0);
  ASSERT_FALSE(neg);
  EXPECT_NE(neg.error().what().find("scale"), std::string::npos);
  auto nan = make_linear(1, 1, std::numeric_limits<double>::quiet_NaN(), 0);
  ASSERT_FALSE(nan);
  EXPECT_NE(nan.error().what().find("offset_x"), std::string::npos);
}

TEST(Calibration, PinholeChecks) {
  EXPECT_TRUE(make_pinhole(k640(), k640(), kIdentity, {25, 0, 0}));
  auto bad_f = k640();
  bad_f.fx = -525;
  auto e = make_pinhole(bad_f, k640(), kIdentity, {0, 0, 0});
  ASSERT_FALSE(e);
  EXPECT_NE(e.error().what().find("range focal lengths must be > 0"), std::string::npos) << e.error().what();
  auto nan_c = k640();
  nan_c.cy = std::nan("");
  e = make_pinhole(k640(), nan_c, kIdentity, {0, 0, 0});
  ASSERT_FALSE(e);
  EXPECT_NE(e.error().what().find("colour.cy"), std::string::npos) << e.error().what();
  auto zero_size = k640();
  zero_size.width = 0;
  EXPECT_FALSE(make_pinhole(zero_size, k640(), kIdentity, {0, 0, 0}));
  EXPECT_FALSE(make_pinhole(k640(), k640(), {2, 0, 0, 0, 1, 0, 0, 0, 1}, {0, 0, 0}));  // not a rotation
  EXPECT_FALSE(make_pinhole(k640(), k640(), {-1, 0, 0, 0, 1, 0, 0, 0, 1}, {0, 0, 0}));  // reflection
  EXPECT_FALSE(make_pinhole(k640(), k640(), kIdentity, {0, std::numeric_limits<double>::infinity(), 0}));
}

TEST(Calibration, SizesMustMatchFrames) {
  auto c = make_pinhole(k640(), k640(), kIdentity, {0, 0, 0});
  ASSERT_TRUE(c);
  EXPECT_TRUE(validate(*c, {640, 480}, {640, 480}));
  auto e = validate(*c, {1296, 964}, {640, 480});
  ASSERT_FALSE(e);
  EXPECT_NE(e.error().what().find("colour intrinsics are for 640x480"), std::string::npos) << e.error().what();
  EXPECT_FALSE(validate(Calibration{}, {0, 480}, {640, 480}));
  EXPECT_FALSE(validate(Calibration{}, {640, 480}, {-5, 480}));
  EXPECT_FALSE(validate(Calibration{}, {640, 480}, {100000, 480}));
}

}  // namespace
}  // namespace rangesift::segment
