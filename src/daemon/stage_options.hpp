#pragma once
// Config sections -> the stages' option structs (the config library knows no stage library; this file does).
#include "config/config.hpp"
#include "daemon/scene.hpp"
#include "db/database.hpp"
#include "fusion/fuser.hpp"
#include "net/udp.hpp"
#include "search/searcher.hpp"
#include "segment/rescaler.hpp"
#include "segment/segmenter.hpp"
#include "sift/sifter.hpp"

namespace rangesift::daemon {

fusion::FuserOptions make_fuser_options(const config::Config& c);
segment::SegmenterOptions make_segmenter_options(const config::Config& c, const config::RuntimeParams& p);
// Range pixels -> colour pixels for co-located cameras with the given intrinsics.
segment::Calibration make_calibration(const config::Config& c, const Intrinsics& colour, const Intrinsics& range);
segment::RescaleOptions make_rescale_options(const config::Config& c, const config::RuntimeParams& p,
                                             const db::Database& db);
sift::SiftOptions make_sift_options(const config::Config& c, const config::RuntimeParams& p);
search::SearchOptions make_search_options(const config::Config& c, const config::RuntimeParams& p);
net::Endpoint make_endpoint(const config::Config& c);

}  // namespace rangesift::daemon
