// The `rangesift camera set` line protocol: request formatting/parsing and the client against a local unix server.
#include "camera/control_protocol.hpp"

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

namespace rangesift::camera {
namespace {

TEST(ControlProtocol, FormatsAndParsesSetRequests) {
  auto line = format_set_request("range", "integration_time_us", 1500);
  ASSERT_TRUE(line);
  EXPECT_EQ(*line, "set range integration_time_us 1500\n");
  auto r = parse_set_request(std::string_view(*line).substr(0, line->size() - 1));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->camera, "range");
  EXPECT_EQ(r->parameter, "integration_time_us");
  EXPECT_EQ(r->value, 1500);
  EXPECT_EQ(format_set_request("colour", "gain_db", 2.5).value(), "set colour gain_db 2.5\n");
  EXPECT_FALSE(format_set_request("", "gain_db", 1));
  EXPECT_FALSE(format_set_request("a b", "gain_db", 1));
  EXPECT_FALSE(format_set_request("a", "gain db", 1));
  EXPECT_FALSE(format_set_request("a", "gain_db", std::nan("")));
  EXPECT_EQ(format_get_request("range", "amplitude_threshold").value(), "get range amplitude_threshold\n");
  EXPECT_FALSE(format_get_request("range", "a b"));
  EXPECT_FALSE(format_get_request("", "gain_db"));
  for (const char* bad : {"get a b 1", "set a b", "set a b x", "set a b 1 extra", "set a b 1e999"}) {
    auto e = parse_set_request(bad);
    ASSERT_FALSE(e) << bad;
    EXPECT_NE(e.error().what().find(bad), std::string::npos);
  }
}

TEST(ControlProtocol, ClientSendsOneLineAndReadsTheReply) {
  char dir[] = "/tmp/rs_ctl_XXXXXX";
  ASSERT_NE(mkdtemp(dir), nullptr);
  const std::string path = std::string(dir) + "/control.sock";
  const int srv = socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strcpy(addr.sun_path, path.c_str());
  ASSERT_EQ(bind(srv, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  ASSERT_EQ(listen(srv, 1), 0);
  std::string received;
  std::thread server([&] {
    const int c = accept(srv, nullptr, nullptr);
    char buf[256];
    while (received.find('\n') == std::string::npos) {
      const ssize_t n = read(c, buf, sizeof buf);
      if (n <= 0) break;
      received.append(buf, static_cast<std::size_t>(n));
    }
    const char reply[] = "error: camera 'range': no such parameter\n";
    (void)!write(c, reply, sizeof reply - 1);
    close(c);
  });
  auto reply = control_request(path, "set range foo 1\n");
  server.join();
  close(srv);
  ASSERT_TRUE(reply) << reply.error().message();
  EXPECT_EQ(received, "set range foo 1\n");
  EXPECT_EQ(*reply, "error: camera 'range': no such parameter\n");
  unlink(path.c_str());

  auto none = control_request(path, "set a b 1\n");
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message().find(path), std::string::npos);
  rmdir(dir);
}

}  // namespace
}  // namespace rangesift::camera
