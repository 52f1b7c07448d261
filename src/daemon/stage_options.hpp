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
// Range pixels -> colour pixels: the config's [calibration]; without one (colocated), co-located cameras with the
// given intrinsics (the synthetic generator's, or equal fields of view for real cameras).
segment::Calibration make_calibration(const config::Config& c, const Intrinsics& colour, const Intrinsics& range);
// The intrinsics the daemon assumes for the camera of `role` when no calibration is given, for frames of `size`: a
// synthetic camera's own field of view (camera.params.hfov_deg, default 60 degrees), otherwise 60 degrees for both
// cameras (equal fields of view). For tools that segment image files with the daemon's settings.
Intrinsics colocated_intrinsics(const config::Config& c, camera::Role role, cv::Size size);
segment::RescaleOptions make_rescale_options(const config::Config& c, const config::RuntimeParams& p,
                                             const db::Database& db);
sift::SiftOptions make_sift_options(const config::Config& c, const config::RuntimeParams& p);
search::SearchOptions make_search_options(const config::Config& c, const config::RuntimeParams& p);
net::Endpoint make_endpoint(const config::Config& c);

}  // namespace rangesift::daemon
