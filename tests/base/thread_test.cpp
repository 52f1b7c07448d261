#include "base/thread.hpp"

#include <gtest/gtest.h>
#include <pthread.h>

#include <thread>

namespace rangesift {
namespace {

TEST(Thread, NamesAreTruncatedTo15Chars) {
  std::thread t([] {
    ASSERT_TRUE(set_current_thread_name("a-very-long-thread-name").has_value());
    char name[32] = {};
    pthread_getname_np(pthread_self(), name, sizeof name);
    EXPECT_STREQ(name, "a-very-long-thr");
  });
  t.join();
}

TEST(Thread, PinToNonexistentCpuIsAClearError) {
  std::thread t([] {
    auto r = pin_current_thread({4000});
    ASSERT_FALSE(r.has_value());
    EXPECT_EQ(r.error().code(), Errc::invalid_argument);
    EXPECT_NE(r.error().message().find("CPU 4000"), std::string::npos);
  });
  t.join();
}

TEST(Thread, PinToCpu0Works) {
  std::thread t([] { EXPECT_TRUE(pin_current_thread({0}).has_value()); });
  t.join();
}

TEST(Thread, FifoPriorityOutOfRangeIsRefused) {
  auto r = set_current_thread_fifo(150);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code(), Errc::invalid_argument);
}

TEST(Thread, FifoEitherWorksOrSaysWhy) {
  std::thread t([] {
    auto r = set_current_thread_fifo(10);
    if (!r) {
      EXPECT_EQ(r.error().code(), Errc::io);
      EXPECT_NE(r.error().errnum(), 0);
      EXPECT_NE(r.error().message().find("SCHED_FIFO"), std::string::npos);
    } else {
      int policy = 0;
      sched_param p{};
      pthread_getschedparam(pthread_self(), &policy, &p);
      EXPECT_EQ(policy, SCHED_FIFO);
      EXPECT_EQ(p.sched_priority, 10);
    }
  });
  t.join();
}

}  // namespace
}  // namespace rangesift
