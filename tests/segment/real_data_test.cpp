#include <gtest/gtest.h>
TEST(RealData, Placeholder) {}
