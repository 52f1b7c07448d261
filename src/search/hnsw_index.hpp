#pragma once
// Approximate nearest neighbours for large databases (10^6 descriptors and up): hnswlib's HNSW graph (Debian
// libhnswlib-dev, header-only, no BLAS or OpenMP, cross-compiles as is), with its distance replaced by our
// Highway uint8 L2 so it is vectorised on every target including NEON (hnswlib's own has SSE/AVX only).
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "base/error.hpp"
#include "search/neighbour_index.hpp"

namespace rangesift::search {

struct HnswParams {
  std::size_t m = 16;                 // graph degree
  std::size_t ef_construction = 100;  // build-time beam
  std::size_t ef_search = 64;         // query-time beam (recall vs speed)
  std::size_t seed = 100;
  unsigned threads = 1;  // build threads
};

class HnswIndex final : public NeighbourIndex {
 public:
  static Result<std::unique_ptr<HnswIndex>> build(const std::uint8_t* rows, std::size_t n, HnswParams params = {});
  // A graph saved by save() for the same rows (the benchmark caches its 10^6 build).
  static Result<std::unique_ptr<HnswIndex>> load(const std::string& path, std::size_t n, HnswParams params = {});
  ~HnswIndex() override;

  void search(const std::uint8_t* queries, std::size_t nq, Neighbour* out) override;
  [[nodiscard]] std::string_view name() const override { return "hnsw"; }
  [[nodiscard]] std::size_t memory_bytes() const override;
  void set_ef(std::size_t ef);
  Status save(const std::string& path) const;

 private:
  struct Impl;
  explicit HnswIndex(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace rangesift::search
