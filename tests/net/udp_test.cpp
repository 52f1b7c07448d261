// The result sender's socket options, read back from the kernel with getsockopt: TTL (multicast and unicast),
// multicast loopback and interface, broadcast; and the clear errors for a bad destination or interface.
// No datagram leaves this process (the multicast traffic test runs in a private network namespace:
// tests/functional/multicast_daemon_test.sh).
#include "net/udp.hpp"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <cerrno>
#include <cstring>

namespace rangesift::net {
namespace {

template <class T>
T option(const Sender& s, int level, int name) {
  T value{};
  socklen_t len = sizeof value;
  EXPECT_EQ(::getsockopt(s.native_handle(), level, name, &value, &len), 0) << std::strerror(errno);
  return value;
}

TEST(UdpSender, MulticastTtlLoopAndInterfaceAreSetAsConfigured) {
  Endpoint ep{.mode = Mode::multicast,
              .address = "239.255.42.99",
              .port = 47999,
              .interface = "lo",
              .ttl = 5,
              .loopback = false};
  auto s = Sender::open(ep);
  ASSERT_TRUE(s) << s.error().message();
  EXPECT_EQ(option<unsigned char>(*s, IPPROTO_IP, IP_MULTICAST_TTL), 5);
  EXPECT_EQ(option<unsigned char>(*s, IPPROTO_IP, IP_MULTICAST_LOOP), 0);
  const auto ifaddr = option<in_addr>(*s, IPPROTO_IP, IP_MULTICAST_IF);
  EXPECT_EQ(ntohl(ifaddr.s_addr), INADDR_LOOPBACK) << "IP_MULTICAST_IF should be lo's address";

  ep.ttl = 32;
  ep.loopback = true;
  ep.interface.clear();
  auto t = Sender::open(ep);
  ASSERT_TRUE(t);
  EXPECT_EQ(option<unsigned char>(*t, IPPROTO_IP, IP_MULTICAST_TTL), 32);
  EXPECT_EQ(option<unsigned char>(*t, IPPROTO_IP, IP_MULTICAST_LOOP), 1);
  EXPECT_EQ(option<in_addr>(*t, IPPROTO_IP, IP_MULTICAST_IF).s_addr, htonl(INADDR_ANY)) << "routing table decides";
}

TEST(UdpSender, UnicastTtlAndBroadcastFlag) {
  Endpoint ep;
  ep.mode = Mode::unicast;
  ep.address = "127.0.0.1";
  ep.ttl = 7;
  auto u = Sender::open(ep);
  ASSERT_TRUE(u) << u.error().message();
  EXPECT_EQ(option<int>(*u, IPPROTO_IP, IP_TTL), 7);
  EXPECT_EQ(option<int>(*u, SOL_SOCKET, SO_BROADCAST), 0);

  ep.mode = Mode::broadcast;
  ep.address = "127.255.255.255";
  ep.ttl = 2;
  auto b = Sender::open(ep);
  ASSERT_TRUE(b) << b.error().message();
  EXPECT_EQ(option<int>(*b, SOL_SOCKET, SO_BROADCAST), 1);
  EXPECT_EQ(option<int>(*b, IPPROTO_IP, IP_TTL), 2);
}

TEST(UdpSender, BadGroupOrInterfaceIsAClearError) {
  const Endpoint ep{
      .mode = Mode::multicast, .address = "10.1.2.3", .port = 47999, .interface = "", .ttl = 1, .loopback = true};
  auto notgroup = Sender::open(ep);
  ASSERT_FALSE(notgroup);
  EXPECT_NE(notgroup.error().what().find("not a multicast group"), std::string::npos) << notgroup.error().what();
  const Endpoint noif_ep{.mode = Mode::multicast,
                         .address = "239.1.2.3",
                         .port = 47999,
                         .interface = "nosuchif0",
                         .ttl = 1,
                         .loopback = true};
  auto noif = Sender::open(noif_ep);
  ASSERT_FALSE(noif);
  EXPECT_NE(noif.error().message().find("output.interface"), std::string::npos) << noif.error().message();
  EXPECT_NE(noif.error().message().find("nosuchif0"), std::string::npos) << noif.error().message();
}

}  // namespace
}  // namespace rangesift::net
