#pragma once
// What the Searcher is configured with and what it reports per segment (shared contract: extend additively).
#include <cstdint>

#include "base/error.hpp"

namespace rangesift::search {

struct SearchOptions {
  float cutoff = 100.f;      // L2 on the 0..255-per-dimension scale; farther neighbours do not vote
  std::uint32_t min_votes = 3;
  float min_margin = 1.2f;   // best votes / runner-up votes needed to name an object
  float ratio = 0.f;         // Lowe's ratio test nearest/second-nearest; 0 = off
  bool verify_geometry = false;
  std::uint32_t min_inliers = 6;
};

// Names the first bad field and its value.
Status validate(const SearchOptions& options);

struct Recognition {
  std::int32_t object_id = -1;  // -1 = no object
  std::int32_t runner_up_id = -1;
  std::uint32_t votes = 0;  // of the best-voted candidate (also when it was not accepted)
  std::uint32_t runner_up_votes = 0;
  std::uint32_t descriptors = 0;  // query descriptors searched
  std::uint32_t inliers = 0;      // geometric inliers of the candidate (verify_geometry only)
  float confidence = 0.f;         // 0..1: vote margin (1 - runner_up/votes), times inliers/votes when verified
  std::int32_t candidate_id = -1;  // best-voted object even when it was rejected (diagnostics)
};

}  // namespace rangesift::search
