#include "search/searcher.hpp"

#include <algorithm>
#include <limits>

#include "search/exact_index.hpp"

namespace rangesift::search {

Searcher::Searcher(const db::Database& db, SearchOptions options)
    : Searcher(db, options, std::make_unique<ExactIndex>(db.descriptors(), db.descriptor_count())) {}

Searcher::Searcher(const db::Database& db, SearchOptions options, std::unique_ptr<NeighbourIndex> index)
    : db_(&db), options_(options), options_ok_(validate(options)), index_(std::move(index)) {
  starts_.reserve(db.object_count());
  for (std::size_t i = 0; i < db.object_count(); ++i) starts_.push_back(db.object(i).first_descriptor);
  votes_.assign(db.object_count(), 0);
}

Status Searcher::set_options(const SearchOptions& options) {
  if (auto s = validate(options); !s) return s;
  options_ = options;
  options_ok_ = {};
  return {};
}

void Searcher::reserve(std::size_t max_keypoints) {
  if (neighbours_.size() < max_keypoints) {
    neighbours_.resize(max_keypoints);
    voter_object_.resize(max_keypoints);
  }
  matches_.reserve(max_keypoints);
  index_->reserve(max_keypoints);
}

std::uint32_t Searcher::object_of(std::int32_t row) const noexcept {
  // Objects hold contiguous descriptor ranges in order; the owner is the last object starting at or before row.
  auto it = std::upper_bound(starts_.begin(), starts_.end(), static_cast<std::uint32_t>(row));
  return static_cast<std::uint32_t>(it - starts_.begin() - 1);
}

Result<Recognition> Searcher::process(const sift::Features& query) {
  if (!options_ok_) return std::unexpected(options_ok_.error());
  const std::size_t n = query.size();
  if (query.descriptors.size() != n * sift::kDescriptorBytes)
    return fail(Errc::invalid_argument, "features: " + std::to_string(query.descriptors.size()) +
                                            " descriptor bytes for " + std::to_string(n) + " keypoints");
  Recognition r;
  r.descriptors = static_cast<std::uint32_t>(n);
  last_n_ = n;
  if (neighbours_.size() < n) {
    neighbours_.resize(n);
    voter_object_.resize(n);
  }
  std::fill(votes_.begin(), votes_.end(), 0u);
  if (n == 0 || votes_.empty()) return r;
  index_->search(query.descriptors.data(), n, neighbours_.data());

  const double cutoff2 = double{options_.cutoff} * options_.cutoff;
  const double ratio2 = double{options_.ratio} * options_.ratio;
  for (std::size_t i = 0; i < n; ++i) {
    const Neighbour& nb = neighbours_[i];
    voter_object_[i] = -1;
    if (nb.index < 0 || double(nb.dist2) > cutoff2) continue;
    if (options_.ratio > 0 && nb.second_dist2 != std::numeric_limits<std::uint32_t>::max() &&
        double(nb.dist2) > ratio2 * double(nb.second_dist2))
      continue;
    const std::uint32_t obj = object_of(nb.index);
    ++votes_[obj];
    voter_object_[i] = static_cast<std::int32_t>(obj);
  }
  std::size_t best = 0, second = votes_.size();
  for (std::size_t o = 1; o < votes_.size(); ++o)
    if (votes_[o] > votes_[best]) best = o;
  for (std::size_t o = 0; o < votes_.size(); ++o)
    if (o != best && (second == votes_.size() || votes_[o] > votes_[second])) second = o;
  if (votes_[best] == 0) return r;
  r.votes = votes_[best];
  r.candidate_id = static_cast<std::int32_t>(db_->object(best).id);
  if (second != votes_.size() && votes_[second] > 0) {
    r.runner_up_votes = votes_[second];
    r.runner_up_id = static_cast<std::int32_t>(db_->object(second).id);
  }
  bool accept = r.votes >= options_.min_votes && double(r.votes) >= double(options_.min_margin) * r.runner_up_votes;
  float confidence = 1.f - float(r.runner_up_votes) / float(r.votes);
  if (accept && options_.verify_geometry) {
    matches_.clear();
    const db::KeypointRecord* kps = db_->keypoints();
    for (std::size_t i = 0; i < n; ++i)
      if (voter_object_[i] == static_cast<std::int32_t>(best)) {
        const auto& k = kps[neighbours_[i].index];
        matches_.push_back({query.keypoints[i].x, query.keypoints[i].y, k.x, k.y});
      }
    const db::ObjectInfo& o = db_->object(best);
    GeometryOptions g;
    g.threshold_px = std::max(4.f, 0.008f * float(std::max(o.width, o.height)));
    r.inliers = homography_inliers(matches_, g);
    accept = r.inliers >= options_.min_inliers;
    confidence *= float(r.inliers) / float(r.votes);
  }
  if (accept) {
    r.object_id = r.candidate_id;
    r.confidence = std::clamp(confidence, 0.f, 1.f);
  }
  return r;
}

}  // namespace rangesift::search
