#pragma once
// The thesis' quality metric (9.3-9.4): the fraction of a query's descriptors whose nearest database neighbour is
// closer than the cutoff *and* belongs to the right object; plus votes (descriptors under the cutoff per object)
// for segment-level recognition. Exact nearest neighbour over the whole database (the thesis' sequential scan).
#include <cstdint>
#include <memory>
#include <vector>

#include "db/database.hpp"
#include "search/exact_index.hpp"
#include "sift/features.hpp"

namespace rangesift::bench::thesis {

inline constexpr int kCutoffs[] = {100, 150, 200};
inline constexpr int kCutoffCount = 3;

struct QueryScore {
  std::uint64_t descriptors = 0;
  std::uint64_t right_under[kCutoffCount] = {};  // NN under cutoff and of the right object
  int top_object[kCutoffCount] = {-1, -1, -1};   // most votes under the cutoff (-1: no votes)
};

class Scorer {
 public:
  explicit Scorer(const db::Database& db);
  // `truth`: the database object id the query shows.
  QueryScore score(const sift::Features& query, std::int32_t truth);

 private:
  const db::Database& db_;
  std::unique_ptr<search::ExactIndex> index_;
  std::vector<search::Neighbour> nn_;
};

}  // namespace rangesift::bench::thesis
