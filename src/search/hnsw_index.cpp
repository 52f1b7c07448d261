#include "search/hnsw_index.hpp"

#include <algorithm>
#include <exception>
#include <filesystem>
#include <thread>
#include <vector>

#include "search/kernels.hpp"

// hnswlib is written with old-style casts and shadowing; keep our warnings for our code only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wold-style-cast"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wpedantic"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wcast-align"
#pragma GCC diagnostic ignored "-Wnull-dereference"
#pragma GCC diagnostic ignored "-Wsign-compare"
// hnswlib 0.6.2's SSE path prefetches one link past the end of a neighbour list (a heap over-read ASan reports);
// we use none of its SIMD distances, so turn that path off. (bench/results/search.md was measured with it on.)
#define NO_MANUAL_VECTORIZATION
#include <hnswlib/hnswlib.h>
#pragma GCC diagnostic pop

namespace rangesift::search {
namespace {

// hnswlib's space interface with our SIMD distance. The parameter pointer carries the dispatched function.
class U8L2Space final : public hnswlib::SpaceInterface<int> {
 public:
  U8L2Space() : fn_(kernel::l2sqr_u8()) {}
  size_t get_data_size() override { return kernel::kDims; }
  hnswlib::DISTFUNC<int> get_dist_func() override { return &distance; }
  void* get_dist_func_param() override { return &fn_; }

 private:
  static int distance(const void* a, const void* b, const void* param) {
    const auto fn = *static_cast<const kernel::L2Fn*>(param);
    return static_cast<int>(fn(static_cast<const std::uint8_t*>(a), static_cast<const std::uint8_t*>(b)));
  }
  kernel::L2Fn fn_;
};

}  // namespace

struct HnswIndex::Impl {
  U8L2Space space;
  std::unique_ptr<hnswlib::HierarchicalNSW<int>> graph;
  std::size_t n = 0;
  HnswParams params;
};

HnswIndex::HnswIndex(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
HnswIndex::~HnswIndex() = default;

Result<std::unique_ptr<HnswIndex>> HnswIndex::build(const std::uint8_t* rows, std::size_t n, HnswParams params) {
  auto impl = std::make_unique<Impl>();
  impl->n = n;
  impl->params = params;
  try {  // hnswlib reports failure (out of memory) by exception; this is set-up, not the per-frame path
    impl->graph = std::make_unique<hnswlib::HierarchicalNSW<int>>(&impl->space, std::max<std::size_t>(n, 1), params.m,
                                                                  params.ef_construction, params.seed);
    const unsigned threads = std::max(1u, params.threads);
    if (threads == 1 || n < 1000) {
      for (std::size_t i = 0; i < n; ++i) impl->graph->addPoint(rows + i * kernel::kDims, i);
    } else {
      // The first point alone (hnswlib needs an entry point before concurrent inserts).
      impl->graph->addPoint(rows, 0);
      std::vector<std::thread> pool;
      std::exception_ptr error;
      for (unsigned t = 0; t < threads; ++t)
        pool.emplace_back([&, t] {
          try {
            for (std::size_t i = 1 + t; i < n; i += threads) impl->graph->addPoint(rows + i * kernel::kDims, i);
          } catch (...) {
            error = std::current_exception();
          }
        });
      for (auto& th : pool) th.join();
      if (error) std::rethrow_exception(error);
    }
  } catch (const std::exception& e) {
    return fail(Errc::exhausted, std::string("hnsw build: ") + e.what());
  }
  impl->graph->setEf(params.ef_search);
  return std::unique_ptr<HnswIndex>(new HnswIndex(std::move(impl)));
}

Result<std::unique_ptr<HnswIndex>> HnswIndex::load(const std::string& path, std::size_t n, HnswParams params) {
  if (!std::filesystem::exists(path)) return fail(Errc::not_found, path + ": no such index file");
  auto impl = std::make_unique<Impl>();
  impl->n = n;
  impl->params = params;
  try {
    impl->graph = std::make_unique<hnswlib::HierarchicalNSW<int>>(&impl->space, path, false, n);
  } catch (const std::exception& e) {
    return fail(Errc::bad_input, path + ": " + e.what());
  }
  if (impl->graph->cur_element_count != n)
    return fail(Errc::bad_input, path + ": index holds " + std::to_string(impl->graph->cur_element_count) +
                                     " points, expected " + std::to_string(n));
  impl->graph->setEf(params.ef_search);
  return std::unique_ptr<HnswIndex>(new HnswIndex(std::move(impl)));
}

Status HnswIndex::save(const std::string& path) const {
  try {
    impl_->graph->saveIndex(path);
  } catch (const std::exception& e) {
    return fail(Errc::io, path + ": " + e.what());
  }
  return {};
}

void HnswIndex::set_ef(std::size_t ef) { impl_->graph->setEf(ef); }

std::size_t HnswIndex::memory_bytes() const {
  const auto& g = *impl_->graph;
  std::size_t upper = 0;
  for (std::size_t i = 0; i < g.cur_element_count; ++i)
    if (g.element_levels_[i] > 0) upper += g.size_links_per_element_ * static_cast<std::size_t>(g.element_levels_[i]);
  return g.max_elements_ * g.size_data_per_element_ + upper + g.max_elements_ * (sizeof(void*) + sizeof(int));
}

void HnswIndex::search(const std::uint8_t* queries, std::size_t nq, Neighbour* out) {
  for (std::size_t q = 0; q < nq; ++q) {
    Neighbour nb;
    if (impl_->n != 0) {
      auto result = impl_->graph->searchKnn(queries + q * kernel::kDims, 2);  // max-heap: farthest on top
      if (result.size() == 2) {
        nb.second_dist2 = static_cast<std::uint32_t>(result.top().first);
        result.pop();
      }
      if (!result.empty()) {
        nb.dist2 = static_cast<std::uint32_t>(result.top().first);
        nb.index = static_cast<std::int32_t>(result.top().second);
      }
    }
    out[q] = nb;
  }
}

}  // namespace rangesift::search
