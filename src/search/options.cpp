#include "search/options.hpp"

#include <cmath>
#include <string>

namespace rangesift::search {

Status validate(const SearchOptions& o) {
  auto bad = [](const char* field, double value, const char* why) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "search option %s = %g: %s", field, value, why);
    return fail(Errc::invalid_argument, buf);
  };
  if (!std::isfinite(o.cutoff) || o.cutoff <= 0 || o.cutoff > 2885.f)  // 2885 > sqrt(128) * 255
    return bad("cutoff", o.cutoff, "must be in (0, 2885] (L2 on the 0..255 scale)");
  if (o.min_votes == 0) return bad("min_votes", 0, "must be at least 1");
  if (!std::isfinite(o.min_margin) || o.min_margin < 1.f) return bad("min_margin", o.min_margin, "must be >= 1");
  if (!std::isfinite(o.ratio) || o.ratio < 0 || o.ratio > 1.f) return bad("ratio", o.ratio, "must be 0 (off) or in (0, 1]");
  if (o.verify_geometry && o.min_inliers < 4)
    return bad("min_inliers", o.min_inliers, "must be at least 4 (a homography needs 4 points)");
  return {};
}

}  // namespace rangesift::search
