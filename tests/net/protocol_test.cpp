#include "net/protocol.hpp"

#include <gtest/gtest.h>

#include <array>
#include <limits>

#include "net/udp.hpp"

namespace rangesift::net {
namespace {

ResultDatagram sample() {
  ResultDatagram d;
  d.sequence = 0x0102030405060708ULL;
  d.sid = 42;
  d.frame_id = 7;
  d.object_id = 3;
  d.runner_up_id = -1;
  d.votes = 17;
  d.runner_up_votes = 2;
  d.descriptors = 311;
  d.box_x = -4;
  d.box_y = 10;
  d.box_w = 120;
  d.box_h = 96;
  d.range_mm = 2512.5f;
  d.scale = 0.75f;
  d.t_capture_ns = 123456789012345;
  d.t_publish_ns = 123456799012345;
  d.flags = kRecognised | kRescaled;
  return d;
}

TEST(Protocol, RoundTripAndFixedLittleEndianLayout) {
  std::array<std::uint8_t, kDatagramBytes> b{};
  encode(sample(), b);
  EXPECT_EQ(b[0], 'R');
  EXPECT_EQ(b[3], 'T');
  EXPECT_EQ(b[4], 1);     // version, LE
  EXPECT_EQ(b[6], 96);    // length, LE
  EXPECT_EQ(b[8], 0x08);  // sequence low byte first
  EXPECT_EQ(b[15], 0x01);
  EXPECT_EQ(b[16], 42);    // sid
  EXPECT_EQ(b[32], 3);     // object id
  EXPECT_EQ(b[36], 0xff);  // runner-up -1
  EXPECT_EQ(b[52], 0xfc);  // box_x -4
  EXPECT_EQ(b[92], 3);     // flags
  auto d = decode(b);
  ASSERT_TRUE(d) << d.error().message();
  EXPECT_EQ(*d, sample());
}

TEST(Protocol, RejectsShortWrongMagicAndVersion) {
  std::array<std::uint8_t, kDatagramBytes> b{};
  encode(sample(), b);
  EXPECT_FALSE(decode(std::span<const std::uint8_t>(b.data(), 50)));
  EXPECT_FALSE(decode(std::span<const std::uint8_t>(b.data(), 4)));
  auto bad = b;
  bad[0] = 'X';
  EXPECT_FALSE(decode(bad));
  bad = b;
  bad[4] = 2;
  EXPECT_EQ(decode(bad).error().code(), Errc::unsupported);
  bad = b;
  bad[6] = 200;  // length beyond what was received
  EXPECT_FALSE(decode(bad));
}

// Found by the datagram fuzzer: a NaN range decoded, then compared unequal to itself after re-encoding.
TEST(Protocol, RejectsNonFiniteRangeOrScale) {
  for (const float bad_value : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    for (const bool in_range : {true, false}) {
      ResultDatagram r = sample();
      (in_range ? r.range_mm : r.scale) = bad_value;
      std::array<std::uint8_t, kDatagramBytes> b{};
      encode(r, b);
      auto d = decode(b);
      ASSERT_FALSE(d);
      EXPECT_NE(d.error().message().find("not a finite number"), std::string::npos) << d.error().message();
    }
  }
}

TEST(Protocol, AcceptsALongerFutureLayout) {
  std::array<std::uint8_t, 128> b{};
  encode(sample(), std::span<std::uint8_t, kDatagramBytes>(b.data(), kDatagramBytes));
  b[6] = 128;
  auto d = decode(b);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->sid, 42u);
}

TEST(Udp, SendAndReceiveOnLoopback) {
  Endpoint ep;
  ep.mode = Mode::unicast;
  ep.address = "127.0.0.1";
  ep.port = static_cast<std::uint16_t>(30000 + ::getpid() % 20000);
  auto rx = Receiver::open(ep);
  ASSERT_TRUE(rx) << rx.error().message();
  auto tx = Sender::open(ep);
  ASSERT_TRUE(tx) << tx.error().message();
  std::array<std::uint8_t, kDatagramBytes> b{};
  encode(sample(), b);
  EXPECT_TRUE(tx->send(b));
  std::array<std::uint8_t, 256> in{};
  auto n = rx->receive(in, 1000);
  ASSERT_TRUE(n);
  ASSERT_EQ(*n, kDatagramBytes);
  EXPECT_EQ(decode(std::span<const std::uint8_t>(in.data(), *n))->sid, 42u);
  EXPECT_EQ(tx->sent(), 1u);
}

TEST(Udp, BadAddressesAreErrors) {
  Endpoint ep;
  ep.address = "not-an-ip";
  EXPECT_FALSE(Sender::open(ep));
  ep.mode = Mode::multicast;
  ep.address = "10.0.0.1";
  auto s = Sender::open(ep);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message().find("not a multicast group"), std::string::npos);
}

TEST(Udp, SendFailureIsCountedNotFatal) {
  Endpoint ep;
  ep.mode = Mode::unicast;
  ep.address = "0.0.0.0";  // sendto fails with EINVAL or succeeds silently depending on the kernel: port 0 fails
  ep.port = 0;
  auto tx = Sender::open(ep);
  ASSERT_TRUE(tx);
  std::array<std::uint8_t, kDatagramBytes> b{};
  EXPECT_FALSE(tx->send(b));
  EXPECT_EQ(tx->failures(), 1u);
}

}  // namespace
}  // namespace rangesift::net
