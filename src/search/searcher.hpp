#pragma once
// The search stage: nearest neighbour of every query descriptor in the object database, a distance cutoff (and an
// optional ratio test), one vote per surviving neighbour for its object, the best-voted object accepted when it has
// enough votes and margin over the runner-up, optionally only after RANSAC geometric verification.
// No per-call allocation once warmed up to the largest query (exact index).
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "base/error.hpp"
#include "db/database.hpp"
#include "search/geometry.hpp"
#include "search/neighbour_index.hpp"
#include "search/options.hpp"
#include "sift/features.hpp"

namespace rangesift::search {

class Searcher {
 public:
  // Exact SIMD scan over the database (the database must outlive the Searcher).
  Searcher(const db::Database& db, SearchOptions options);
  // Any index over db.descriptors() rows, e.g. HnswIndex for 10^6+ descriptors.
  Searcher(const db::Database& db, SearchOptions options, std::unique_ptr<NeighbourIndex> index);

  Result<Recognition> process(const sift::Features& query);
  // Start-up: sizes every buffer for queries of up to max_keypoints, so process() then allocates nothing.
  void reserve(std::size_t max_keypoints);
  Status set_options(const SearchOptions& options);
  [[nodiscard]] const SearchOptions& options() const noexcept { return options_; }
  [[nodiscard]] const NeighbourIndex& index() const noexcept { return *index_; }

  // Of the last process() call: each query descriptor's neighbours, and votes per object index.
  [[nodiscard]] std::span<const Neighbour> neighbours() const noexcept { return {neighbours_.data(), last_n_}; }
  [[nodiscard]] std::span<const std::uint32_t> votes() const noexcept { return votes_; }

 private:
  [[nodiscard]] std::uint32_t object_of(std::int32_t row) const noexcept;

  const db::Database* db_;
  SearchOptions options_;
  Status options_ok_;
  std::unique_ptr<NeighbourIndex> index_;
  std::vector<std::uint32_t> starts_;  // first descriptor of each object index
  std::vector<Neighbour> neighbours_;
  std::vector<std::int32_t> voter_object_;  // object index each query descriptor voted for, -1 none
  std::vector<std::uint32_t> votes_;
  std::vector<PointMatch> matches_;
  std::size_t last_n_ = 0;
};

}  // namespace rangesift::search
