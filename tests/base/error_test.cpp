#include "base/error.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cerrno>

#include "base/posix.hpp"

namespace rangesift {
namespace {

TEST(Error, MessageCarriesWhatAndErrno) {
  const Error e(Errc::io, "open(/nonexistent)", ENOENT);
  EXPECT_EQ(e.code(), Errc::io);
  EXPECT_EQ(e.errnum(), ENOENT);
  EXPECT_EQ(e.message(), "open(/nonexistent): No such file or directory");
}

TEST(Error, ContextPrefixesTheSubject) {
  const Error e = Error(Errc::bad_input, "wrong magic").context("objects.rsdb");
  EXPECT_EQ(e.message(), "objects.rsdb: wrong magic");
  EXPECT_EQ(e.code(), Errc::bad_input);
}

TEST(Error, FailBuildsAnUnexpected) {
  const Result<int> r = fail(Errc::invalid_argument, "bins = 0: must be 1..64");
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().what(), "bins = 0: must be 1..64");
  EXPECT_EQ(to_string(r.error().code()), "invalid argument");
}

TEST(PosixCall, ReportsErrnoAndName) {
  auto r = posix_call("open(/nonexistent/x)", [] { return ::open("/nonexistent/x", O_RDONLY); });
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().errnum(), ENOENT);
  EXPECT_NE(r.error().message().find("open(/nonexistent/x)"), std::string::npos);
}

TEST(PosixCall, PassesSuccessThrough) {
  auto r = posix_call("open(/dev/null)", [] { return ::open("/dev/null", O_RDONLY); });
  ASSERT_TRUE(r.has_value());
  EXPECT_GE(*r, 0);
  ::close(*r);
}

}  // namespace
}  // namespace rangesift
