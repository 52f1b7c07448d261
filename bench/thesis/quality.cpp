#include "bench/thesis/quality.hpp"

#include <cmath>
#include <map>

namespace rangesift::bench::thesis {

Scorer::Scorer(const db::Database& db)
    : db_(db), index_(std::make_unique<search::ExactIndex>(db.descriptors(), db.descriptor_count())) {}

QueryScore Scorer::score(const sift::Features& query, std::int32_t truth) {
  QueryScore s;
  s.descriptors = query.size();
  if (query.size() == 0 || db_.descriptor_count() == 0) return s;
  nn_.resize(query.size());
  index_->search(query.descriptors.data(), query.size(), nn_.data());
  std::map<std::int32_t, int> votes[kCutoffCount];
  for (const auto& n : nn_) {
    if (n.index < 0) continue;
    const double d = std::sqrt(static_cast<double>(n.dist2));
    const auto object = static_cast<std::int32_t>(db_.descriptor_objects()[n.index]);
    for (int c = 0; c < kCutoffCount; ++c) {
      if (d < kCutoffs[c]) {
        ++votes[c][object];
        if (object == truth) ++s.right_under[c];
      }
    }
  }
  for (int c = 0; c < kCutoffCount; ++c) {
    int best = 0;
    for (const auto& [object, v] : votes[c]) {
      if (v > best) {
        best = v;
        s.top_object[c] = object;
      }
    }
  }
  return s;
}

}  // namespace rangesift::bench::thesis
