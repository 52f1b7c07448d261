#pragma once
// The SIFT settings a database records (db::BuildParams), taken from the Sifter options that described its objects,
// so every builder (rangesift db build, the demo database, rangesift-bench) writes them alike. Header-only: the db
// library itself does not depend on the SIFT library.
#include "db/format.hpp"
#include "sift/sifter.hpp"

namespace rangesift::db {

inline BuildParams build_params_of(const sift::SiftOptions& o) {
  BuildParams p{};
  p.first_octave = o.first_octave;
  p.octaves = o.octaves;
  p.intervals = o.intervals;
  p.sigma = o.sigma;
  p.contrast_threshold = o.contrast_threshold;
  p.edge_threshold = o.edge_threshold;
  return p;
}

}  // namespace rangesift::db
