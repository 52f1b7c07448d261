#include "fusion/fuser.hpp"

#include <cstdio>

namespace rangesift::fusion {

std::string to_string(const FuserStats& s) {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "published=%llu rejected_gap=%llu colour_in=%llu range_in=%llu colour_unpaired=%llu "
                "range_unpaired=%llu",
                static_cast<unsigned long long>(s.published), static_cast<unsigned long long>(s.rejected_gap),
                static_cast<unsigned long long>(s.colour_in), static_cast<unsigned long long>(s.range_in),
                static_cast<unsigned long long>(s.colour_unpaired), static_cast<unsigned long long>(s.range_unpaired));
  return buf;
}

}  // namespace rangesift::fusion
