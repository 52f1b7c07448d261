// bench_search: 500 real SIFT query descriptors against 10k / 100k (and 10^6 with --full) database descriptors.
// Side by side in one run, single thread: FAISS IndexFlatL2 (OpenBLAS), OpenCV BFMatcher, our exact scan (best
// kernel + the portable Highway kernel), our hnsw index. Reports p50/p99/max per 500-query batch, ratios, identical-
// result checks, the measured int8 MAC peak and our fraction of it, build time and memory, and at every size the
// voted winner of exact vs hnsw on real query segments (plus recognition accuracy against the cutoff).
//
// Data (synthetic-from-real): descriptors are OpenCV-SIFT descriptors of 10 real reference images (img1 of the 8
// Oxford sequences, the Ace cover, iguazu img1), first at their own size, then of rotated and rescaled views of the
// same images, view after view, until the database size is reached; each descriptor belongs to its source image's
// object. Query segments are real photos not in the database (Oxford img2..img6, Ace_1), 500 descriptors each.
// Everything is cached in the build tree (bench/search/cache) so only the first run extracts features.
#include <dlfcn.h>
#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <numeric>
#include <opencv2/core/utility.hpp>
#include <random>
#include <string>
#include <vector>

#include "db/builder.hpp"
#include "db/database.hpp"
#include "reference_features.hpp"
#include "search/exact_index.hpp"
#include "search/hnsw_index.hpp"
#include "search/kernels.hpp"

#if RANGESIFT_WITH_FAISS
#include <faiss/IndexFlat.h>
#include <omp.h>
#endif
#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace rs = rangesift;
namespace search = rangesift::search;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

const std::string kData = RANGESIFT_DATA_DIR;
const std::string kCache = BENCH_CACHE_DIR;
const char* kSequences[] = {"bark", "bikes", "boat", "graf", "leuven", "trees", "ubc", "wall"};

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// Search timings are this thread's CPU time: the benchmark machine is shared (load average 10-20 on 2 cores while
// these figures were taken), and wall time would mostly measure the other processes. Every method is single-threaded
// and runs on the calling thread (FAISS with OpenMP and OpenBLAS at 1 thread).
double thread_cpu_ms() {
  timespec ts{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) / 1e6;
}

struct Stats {
  double p50 = 0, p99 = 0, max = 0, min = 0;
};
Stats stats(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  auto at = [&](double p) {
    return v[std::min(v.size() - 1, static_cast<std::size_t>(p * double(v.size() - 1) + 0.5))];
  };
  return {at(0.5), at(0.99), v.back(), v.front()};
}

// ---- data --------------------------------------------------------------------------------------------------------
struct Pool {
  std::vector<std::uint8_t> desc;
  std::vector<std::uint32_t> object;
  std::vector<rs::db::KeypointRecord> kps;
  std::size_t size() const { return object.size(); }
};

std::vector<std::pair<std::string, std::string>> reference_images() {
  std::vector<std::pair<std::string, std::string>> v;
  for (const char* s : kSequences) v.emplace_back(s, std::string("oxford_affine/") + s + "/img1.png");
  v.emplace_back("ace", "recognition_pairs/stanford_mvs_ace/Ace_0.png");
  v.emplace_back("iguazu", "oxford_affine/iguazu/img1.pgm");
  return v;
}

template <class T>
void write_vec(std::ofstream& out, const std::vector<T>& v) {
  const std::uint64_t n = v.size();
  out.write(reinterpret_cast<const char*>(&n), 8);
  out.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
}
template <class T>
bool read_vec(std::ifstream& in, std::vector<T>& v) {
  std::uint64_t n = 0;
  if (!in.read(reinterpret_cast<char*>(&n), 8)) return false;
  v.resize(n);
  return static_cast<bool>(in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T))));
}

void append(Pool& p, const rs::sift::Features& f, std::uint32_t object, std::size_t limit) {
  for (std::size_t i = 0; i < f.size() && p.size() < limit; ++i) {
    p.desc.insert(p.desc.end(), f.descriptors.begin() + std::ptrdiff_t(i * 128),
                  f.descriptors.begin() + std::ptrdiff_t((i + 1) * 128));
    p.object.push_back(object);
    const auto& k = f.keypoints[i];
    p.kps.push_back({k.x, k.y, k.sigma, k.angle});
  }
}

// View v of every reference image: v = 0 the image itself, then rotations by 23-degree steps at scales 1, 0.8, 0.64.
Pool make_real_pool(std::size_t target);

// Beyond 100k real descriptors: noisy copies of the real ones (Gaussian sigma 6 per byte, clipped; distance to the
// original ~ 96, the range of true matches), each labelled with its original's object. Extracting 10^6 real
// descriptors takes over an hour on this shared machine; the copies keep the real descriptor distribution.
Pool make_pool(std::size_t target) {
  constexpr std::size_t kReal = 100000;
  if (target <= kReal) return make_real_pool(target);
  Pool p = make_real_pool(kReal);
  p.desc.reserve(target * 128);
  std::mt19937 rng(1234);
  std::normal_distribution<float> noise(0.f, 6.f);
  for (std::size_t i = 0; p.size() < target; i = (i + 1) % kReal) {
    for (std::size_t k = 0; k < 128; ++k)
      p.desc.push_back(
          static_cast<std::uint8_t>(std::clamp(std::lround(float(p.desc[i * 128 + k]) + noise(rng)), 0L, 255L)));
    p.object.push_back(p.object[i]);
    p.kps.push_back(p.kps[i]);
  }
  return p;
}

Pool make_real_pool(std::size_t target) {
  const std::string file = kCache + "/pool_" + std::to_string(target) + ".bin";
  Pool p;
  if (std::ifstream in(file, std::ios::binary);
      in && read_vec(in, p.desc) && read_vec(in, p.object) && read_vec(in, p.kps))
    return p;
  const auto refs = reference_images();
  std::vector<cv::Mat> images;
  for (const auto& [name, rel] : refs) images.push_back(rs::testing::load_gray(kData + "/" + rel));
  std::fprintf(stderr, "bench_search: extracting %zu descriptors (cached in %s) ...\n", target, file.c_str());
  for (int view = 0; p.size() < target; ++view) {
    for (std::size_t o = 0; o < images.size() && p.size() < target; ++o) {
      cv::Mat img = images[o];
      if (view > 0) {
        const double angle = 23.0 * view, scale = (view % 3 == 0) ? 1.0 : (view % 3 == 1 ? 0.8 : 0.64);
        const cv::Point2f c(float(img.cols) / 2, float(img.rows) / 2);
        cv::Mat m = cv::getRotationMatrix2D(c, angle, scale);
        cv::warpAffine(img, img, m, img.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
      }
      append(p, rs::testing::opencv_sift(img), static_cast<std::uint32_t>(o), target);
    }
    std::fprintf(stderr, "  view %d: %zu descriptors\n", view, p.size());
  }
  fs::create_directories(kCache);
  std::ofstream out(file, std::ios::binary);
  write_vec(out, p.desc);
  write_vec(out, p.object);
  write_vec(out, p.kps);
  return p;
}

struct Segment {
  std::uint32_t truth;  // object index of the reference image
  std::vector<std::uint8_t> desc;
};

std::vector<Segment> make_segments(std::size_t per_image, std::size_t images_per_seq) {
  const std::string file =
      kCache + "/segments_" + std::to_string(per_image) + "_" + std::to_string(images_per_seq) + ".bin";
  std::vector<Segment> out;
  if (std::ifstream in(file, std::ios::binary); in) {
    std::uint64_t n = 0;
    in.read(reinterpret_cast<char*>(&n), 8);
    out.resize(n);
    for (auto& s : out) {
      in.read(reinterpret_cast<char*>(&s.truth), 4);
      read_vec(in, s.desc);
    }
    if (in) return out;
    out.clear();
  }
  std::vector<std::pair<std::uint32_t, std::string>> queries;
  for (std::uint32_t o = 0; o < 8; ++o)
    for (std::size_t i = 2; i < 2 + images_per_seq; ++i)
      queries.emplace_back(o, std::string("oxford_affine/") + kSequences[o] + "/img" + std::to_string(i) + ".png");
  queries.emplace_back(8, "recognition_pairs/stanford_mvs_ace/Ace_1.png");
  std::mt19937 rng(7);
  for (const auto& [truth, rel] : queries) {
    const auto f = rs::testing::opencv_sift(rs::testing::load_gray(kData + "/" + rel));
    std::vector<std::size_t> order(f.size());
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), rng);  // a segment = a random 500 of the photo's descriptors
    for (std::size_t s = 0; s < per_image && (s + 1) * 500 <= order.size(); ++s) {
      Segment seg{truth, {}};
      for (std::size_t i = s * 500; i < (s + 1) * 500; ++i)
        seg.desc.insert(seg.desc.end(), f.descriptors.begin() + std::ptrdiff_t(order[i] * 128),
                        f.descriptors.begin() + std::ptrdiff_t((order[i] + 1) * 128));
      out.push_back(std::move(seg));
    }
  }
  fs::create_directories(kCache);
  std::ofstream o(file, std::ios::binary);
  const std::uint64_t n = out.size();
  o.write(reinterpret_cast<const char*>(&n), 8);
  for (const auto& s : out) {
    o.write(reinterpret_cast<const char*>(&s.truth), 4);
    write_vec(o, s.desc);
  }
  return out;
}

// ---- the machine's int8 multiply-accumulate peak ----------------------------------------------------------------
#if defined(__x86_64__)
// 16 independent VPDPBUSD chains in registers (written in asm so the compiler cannot spill or fold them); the best
// of 200 short trials, so a busy shared machine lowers the figure as little as possible.
__attribute__((target("avx512f,avx512bw,avx512vnni"), noinline)) double vnni_peak_gmacs() {
  double best = 0;
  for (int trial = 0; trial < 200; ++trial) {
    std::uint64_t iters = 100'000;
    const auto t0 = Clock::now();
    __asm__ volatile(
        "vpternlogd $0xff, %%zmm16, %%zmm16, %%zmm16\n"
        "vpternlogd $0xff, %%zmm17, %%zmm17, %%zmm17\n"
        "1:\n"
        "vpdpbusd %%zmm17, %%zmm16, %%zmm0\n"
        "vpdpbusd %%zmm17, %%zmm16, %%zmm1\n"
        "vpdpbusd %%zmm17, %%zmm16, %%zmm2\n"
        "vpdpbusd %%zmm17, %%zmm16, %%zmm3\n"
        "vpdpbusd %%zmm17, %%zmm16, %%zmm4\n"
        "vpdpbusd %%zmm17, %%zmm16, %%zmm5\n"
        "vpdpbusd %%zmm17, %%zmm16, %%zmm6\n"
        "vpdpbusd %%zmm17, %%zmm16, %%zmm7\n"
        "vpdpbusd %%zmm17, %%zmm16, %%zmm8\n"
        "vpdpbusd %%zmm17, %%zmm16, %%zmm9\n"
        "vpdpbusd %%zmm17, %%zmm16, %%zmm10\n"
        "vpdpbusd %%zmm17, %%zmm16, %%zmm11\n"
        "vpdpbusd %%zmm17, %%zmm16, %%zmm12\n"
        "vpdpbusd %%zmm17, %%zmm16, %%zmm13\n"
        "vpdpbusd %%zmm17, %%zmm16, %%zmm14\n"
        "vpdpbusd %%zmm17, %%zmm16, %%zmm15\n"
        "dec %0\n"
        "jnz 1b\n"
        : "+r"(iters)
        :
        : "zmm0", "zmm1", "zmm2", "zmm3", "zmm4", "zmm5", "zmm6", "zmm7", "zmm8", "zmm9", "zmm10", "zmm11", "zmm12",
          "zmm13", "zmm14", "zmm15", "zmm16", "zmm17", "cc");
    const double s = ms_since(t0) / 1000.0;  // wall: a preempted trial only lowers the figure, and the best is kept
    best = std::max(best, 100'000.0 * 16 * 64 / s / 1e9);
  }
  return best;
}
#endif

// ---- references ---------------------------------------------------------------------------------------------------
void single_thread_references() {
  cv::setNumThreads(1);
#if RANGESIFT_WITH_FAISS
  omp_set_num_threads(1);
#endif
  // OpenBLAS has its own threads; its setter exists only when Debian's BLAS alternative is OpenBLAS.
  using SetThreads = void (*)(int);
  if (auto* fn = reinterpret_cast<SetThreads>(::dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) fn(1);
}

std::string blas_in_use() {
  Dl_info info{};
  void* sym = ::dlsym(RTLD_DEFAULT, "sgemm_");
  if (sym != nullptr && ::dladdr(sym, &info) != 0 && info.dli_fname != nullptr) {
    std::error_code ec;
    auto real = fs::canonical(info.dli_fname, ec);
    return ec ? info.dli_fname : real.string();
  }
  return "?";
}

long peak_rss_kb() {
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

// ---- voting (the Searcher's rule, on precomputed neighbours) ------------------------------------------------------
std::int32_t winner(const std::vector<search::Neighbour>& nb, const std::vector<std::uint32_t>& object_of_row,
                    float cutoff, std::uint32_t objects, std::uint32_t min_votes = 3) {
  std::vector<std::uint32_t> votes(objects, 0);
  const double c2 = double(cutoff) * cutoff;
  for (const auto& n : nb)
    if (n.index >= 0 && double(n.dist2) <= c2) ++votes[object_of_row[std::size_t(n.index)]];
  std::size_t best = 0;
  for (std::size_t o = 1; o < votes.size(); ++o)
    if (votes[o] > votes[best]) best = o;
  return !votes.empty() && votes[best] >= min_votes ? std::int32_t(best) : -1;
}

struct Row {
  std::string name;
  Stats t;
  double build_ms = 0;
  std::size_t memory = 0;
  std::string identical;
};

}  // namespace

int main(int argc, char** argv) {
  bool smoke = false, full = false, hnsw_1m = false, only_1m = false;
  std::vector<std::size_t> only_sizes;  // --size N (repeatable): re-measure one size alone, e.g. on a quiet machine
  std::size_t hnsw_m = 16, hnsw_efc = 100;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--smoke")
      smoke = true;
    else if (a == "--full")
      full = true;
    else if (a == "--hnsw-1m")
      hnsw_1m = true;  // build the 10^6 graph if not cached (hours on a loaded machine)
    else if (a == "--only-1m")
      only_1m = full = true;  // 10^6 only, ours only (exact + hnsw)
    else if (a == "--size" && i + 1 < argc)
      only_sizes.push_back(std::stoul(argv[++i]));
    else if (a == "--hnsw-m" && i + 1 < argc)
      hnsw_m = std::stoul(argv[++i]);
    else if (a == "--hnsw-efc" && i + 1 < argc)
      hnsw_efc = std::stoul(argv[++i]);
    else {
      std::fprintf(stderr,
                   "usage: bench_search [--smoke | --full [--hnsw-1m] | --only-1m | --size N ...] [--hnsw-m M] "
                   "[--hnsw-efc EF]\n");
      return 2;
    }
  }
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // progress visible while redirected
  single_thread_references();
  const auto best = search::kernel::best_kernel();
  std::printf("# bench_search (%s)\n\nkernel: %s; BLAS: %s\n\n", smoke ? "smoke" : (full ? "full" : "default"),
              std::string(search::kernel::to_string(best.isa)).c_str(), blas_in_use().c_str());
  double peak = 0;
#if defined(__x86_64__)
  if (best.isa == search::kernel::Isa::avx512_vnni) {
    peak = vnni_peak_gmacs();
    std::printf("measured int8 MAC peak (VPDPBUSD, 16 chains, 1 core): %.1f GMAC/s\n\n", peak);
  }
#endif

  std::vector<std::size_t> sizes = smoke ? std::vector<std::size_t>{2000} : std::vector<std::size_t>{10000, 100000};
  if (full) sizes.push_back(1000000);
  if (only_1m) sizes = {1000000};
  if (!only_sizes.empty()) {
    std::sort(only_sizes.begin(), only_sizes.end());
    sizes = only_sizes;
  }
  const std::size_t nq = smoke ? 100 : 500;
  const int reps_base = smoke ? 2 : 15;
  const Pool pool = make_pool(sizes.back());
  // Queries: 500 real descriptors of boat/img2 (not in the database).
  const auto qf = rs::testing::opencv_sift(rs::testing::load_gray(kData + "/oxford_affine/boat/img2.png"));
  std::vector<std::uint8_t> queries(qf.descriptors.begin(), qf.descriptors.begin() + std::ptrdiff_t(nq * 128));
  std::vector<float> queries_f(queries.begin(), queries.end());
  const auto segments = make_segments(smoke ? 1 : 3, smoke ? 1 : 5);

  for (const std::size_t n : sizes) {
    const int reps = n >= 1000000 ? 5 : reps_base;
    std::printf("## %zu database descriptors, %zu queries per batch, %d batches\n\n", n, nq, reps);
    // Database file: objects contiguous, as `db build` writes it.
    rs::db::DatabaseBuilder builder(rs::db::OctaveMode::multi, 0.f);
    const auto refs = reference_images();
    for (std::uint32_t o = 0; o < refs.size(); ++o) {
      rs::db::NewObject obj;
      obj.name = refs[o].first;
      obj.image_path = refs[o].second;
      for (std::size_t i = 0; i < n; ++i)
        if (pool.object[i] == o) {
          obj.descriptors.insert(obj.descriptors.end(), pool.desc.begin() + std::ptrdiff_t(i * 128),
                                 pool.desc.begin() + std::ptrdiff_t((i + 1) * 128));
          obj.keypoints.push_back(pool.kps[i]);
        }
      (void)builder.add(std::move(obj));
    }
    fs::create_directories(kCache);
    const std::string db_path = kCache + "/bench_" + std::to_string(n) + ".rsdb";
    auto t0 = Clock::now();
    if (auto s = builder.write(db_path); !s) {
      std::fprintf(stderr, "bench_search: %s\n", s.error().message().c_str());
      return 1;
    }
    const double write_ms = ms_since(t0);
    t0 = Clock::now();
    auto db = rs::db::Database::open(db_path);
    const double open_ms = ms_since(t0);
    t0 = Clock::now();
    auto db_nock = rs::db::Database::open(db_path, {.verify_checksum = false});
    const double open_nock_ms = ms_since(t0);
    if (!db || !db_nock) {
      std::fprintf(stderr, "bench_search: cannot open %s\n", db_path.c_str());
      return 1;
    }
    std::printf(
        "database file: %.1f MB, write (temp+fsync+rename) %.0f ms, open+validate %.1f ms (%.1f ms without "
        "checksum)\n\n",
        double(db->file_bytes()) / 1e6, write_ms, open_ms, open_nock_ms);
    const std::uint8_t* rows = db->descriptors();
    std::vector<std::uint32_t> object_of_row(n);
    for (std::size_t i = 0; i < db->object_count(); ++i)
      for (std::uint32_t k = 0; k < db->object(i).descriptor_count; ++k)
        object_of_row[db->object(i).first_descriptor + k] = std::uint32_t(i);

    // Every method is built first, then the batches run round-robin (method A, B, C, A, B, C, ...) so that load
    // from other processes on this shared machine hits all methods alike; min (best batch) is also reported.
    struct Method {
      Row row;
      std::function<void()> run;
      std::function<std::string()> check;
      int reps;
      std::vector<double> times;
    };
    std::vector<Method> methods;
    std::vector<search::Neighbour> ours(nq);
    t0 = Clock::now();
    search::ExactIndex exact(rows, n, best);
    methods.push_back({{std::string("ours exact (") + std::string(search::kernel::to_string(best.isa)) + ")",
                        {},
                        ms_since(t0),
                        exact.memory_bytes(),
                        ""},
                       [&] { exact.search(queries.data(), nq, ours.data()); },
                       [] { return std::string("reference"); },
                       reps,
                       {}});
    exact.search(queries.data(), nq, ours.data());  // reference answer (and warm-up)
    std::unique_ptr<search::ExactIndex> hwy;
    std::vector<search::Neighbour> hwy_out(nq);
    if (best.isa != search::kernel::Isa::highway && n <= 100000 && !only_1m) {
      t0 = Clock::now();
      hwy = std::make_unique<search::ExactIndex>(rows, n, search::kernel::kernel_for(search::kernel::Isa::highway));
      methods.push_back({{"ours exact (highway fallback)", {}, ms_since(t0), hwy->memory_bytes(), ""},
                         [&] { hwy->search(queries.data(), nq, hwy_out.data()); },
                         [&] {
                           std::size_t same = 0;
                           for (std::size_t i = 0; i < nq; ++i)
                             same += hwy_out[i].index == ours[i].index && hwy_out[i].dist2 == ours[i].dist2;
                           return std::to_string(same) + "/" + std::to_string(nq);
                         },
                         std::max(2, reps / 3),
                         {}});
    }
#if RANGESIFT_WITH_FAISS
    std::vector<float> rows_f(only_1m ? std::size_t{0} : n * 128);
    std::copy(rows, rows + rows_f.size(), rows_f.begin());
    t0 = Clock::now();
    faiss::IndexFlatL2 flat(128);
    if (!only_1m) flat.add(faiss::Index::idx_t(n), rows_f.data());
    const double faiss_build = ms_since(t0);
    std::vector<float> fdist(nq * 2);
    std::vector<faiss::Index::idx_t> fidx(nq * 2);
    if (!only_1m)
      methods.push_back({{"FAISS IndexFlatL2", {}, faiss_build, n * 128 * sizeof(float), ""},
                         [&] { flat.search(faiss::Index::idx_t(nq), queries_f.data(), 2, fdist.data(), fidx.data()); },
                         [&] {
                           // Same row, or a row at exactly our distance (a tie FAISS orders differently; its float
                           // distances carry rounding, so a tie is judged on the exact integer distance of its row).
                           std::size_t same = 0, ties = 0;
                           for (std::size_t i = 0; i < nq; ++i) {
                             if (fidx[2 * i] == ours[i].index) {
                               ++same;
                             } else if (fidx[2 * i] >= 0 &&
                                        search::kernel::l2sqr_u8_scalar(queries.data() + i * 128,
                                                                        rows + std::size_t(fidx[2 * i]) * 128) ==
                                            ours[i].dist2) {
                               ++ties;
                             }
                           }
                           return std::to_string(same) + "/" + std::to_string(nq) +
                                  (ties ? " (+" + std::to_string(ties) + " ties)" : "");
                         },
                         reps,
                         {}});
#endif
    cv::Mat bf_rows, bf_q;
    cv::BFMatcher bf(cv::NORM_L2);
    std::vector<std::vector<cv::DMatch>> bf_m;
    if (n <= 262143) {  // OpenCV's BFMatcher aborts above 2^18-1 training rows
      bf_rows.create(int(n), 128, CV_32F);
      bf_q.create(int(nq), 128, CV_32F);
      for (std::size_t i = 0; i < n * 128; ++i) bf_rows.ptr<float>()[i] = rows[i];
      for (std::size_t i = 0; i < nq * 128; ++i) bf_q.ptr<float>()[i] = queries[i];
      methods.push_back({{"OpenCV BFMatcher", {}, 0, n * 128 * sizeof(float), ""},
                         [&] { bf.knnMatch(bf_q, bf_rows, bf_m, 2); },
                         [&] {
                           std::size_t same = 0;
                           for (std::size_t i = 0; i < nq; ++i)
                             same += !bf_m[i].empty() && bf_m[i][0].trainIdx == ours[i].index;
                           return std::to_string(same) + "/" + std::to_string(nq);
                         },
                         n > 50000 ? std::max(2, reps / 5) : reps,
                         {}});
    }
    // hnsw (cached graph for 10^6: its build takes minutes).
    std::unique_ptr<search::HnswIndex> hnsw;
    double hnsw_build_ms = 0;
    {
      const search::HnswParams hp{
          .m = hnsw_m, .ef_construction = hnsw_efc, .ef_search = 64, .seed = 100, .threads = n >= 1000000 ? 2u : 1u};
      const std::string graph = kCache + "/hnsw_" + std::to_string(n) + "_m" + std::to_string(hnsw_m) + "_efc" +
                                std::to_string(hnsw_efc) + ".bin";
      const std::string meta = graph + ".build_ms";
      if (n >= 100000) {
        if (auto l = search::HnswIndex::load(graph, n, hp)) {
          hnsw = std::move(*l);
          std::ifstream(meta) >> hnsw_build_ms;
        }
      }
      if (!hnsw && n >= 1000000 && !hnsw_1m) {
        std::printf("hnsw at %zu: no cached graph (%s) and --hnsw-1m not given: not measured\n\n", n, graph.c_str());
      } else if (!hnsw) {
        t0 = Clock::now();
        auto b = search::HnswIndex::build(rows, n, hp);
        hnsw_build_ms = ms_since(t0);
        if (!b) {
          std::fprintf(stderr, "bench_search: %s\n", b.error().message().c_str());
          return 1;
        }
        hnsw = std::move(*b);
        if (n >= 100000) {
          (void)hnsw->save(graph);
          std::ofstream(meta) << hnsw_build_ms;
        }
      }
    }
    std::vector<std::size_t> efs = !hnsw   ? std::vector<std::size_t>{}
                                   : smoke ? std::vector<std::size_t>{32}
                                           : std::vector<std::size_t>{16, 32, 64};
    std::vector<std::vector<search::Neighbour>> hnsw_out(efs.size(), std::vector<search::Neighbour>(nq));
    for (std::size_t e = 0; e < efs.size(); ++e)
      methods.push_back({{"ours hnsw M=" + std::to_string(hnsw_m) + " efc=" + std::to_string(hnsw_efc) +
                              " ef=" + std::to_string(efs[e]),
                          {},
                          hnsw_build_ms,
                          hnsw->memory_bytes(),
                          ""},
                         [&, e] {
                           hnsw->set_ef(efs[e]);
                           hnsw->search(queries.data(), nq, hnsw_out[e].data());
                         },
                         [&, e] {
                           std::size_t same = 0;
                           for (std::size_t i = 0; i < nq; ++i) same += hnsw_out[e][i].index == ours[i].index;
                           return "recall@1 " + std::to_string(same) + "/" + std::to_string(nq);
                         },
                         reps,
                         {}});
    for (auto& m : methods) m.run();  // warm-up
    for (int rep = 0; rep < reps; ++rep)
      for (auto& m : methods)
        if (rep < m.reps) {
          const double c = thread_cpu_ms();
          m.run();
          m.times.push_back(thread_cpu_ms() - c);
        }
    exact.search(queries.data(), nq, ours.data());
    std::vector<Row> table;
    for (auto& m : methods) {
      m.row.t = stats(m.times);
      m.row.identical = m.check();
      table.push_back(m.row);
    }
    const Row& r_exact = table.front();
    double faiss_p50 = 0;
    for (const auto& r : table)
      if (r.name.starts_with("FAISS")) faiss_p50 = r.t.p50;
    double faiss_min = 0;
    for (const auto& r : table)
      if (r.name.starts_with("FAISS")) faiss_min = r.t.min;
    std::printf(
        "| method (thread CPU time per query batch) | p50 ms | p99 ms | max ms | min ms | FAISS/this (p50) | "
        "FAISS/this (min) | build ms | memory MB | same nearest row as ours |\n");
    std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---|\n");
    for (const auto& r : table) {
      char a50[32] = "-", amin[32] = "-";
      if (faiss_p50 > 0) std::snprintf(a50, sizeof a50, "%.2fx", faiss_p50 / r.t.p50);
      if (faiss_min > 0) std::snprintf(amin, sizeof amin, "%.2fx", faiss_min / r.t.min);
      std::printf("| %s | %.2f | %.2f | %.2f | %.2f | %s | %s | %.0f | %.1f | %s |\n", r.name.c_str(), r.t.p50, r.t.p99,
                  r.t.max, r.t.min, a50, amin, r.build_ms, double(r.memory) / 1e6, r.identical.c_str());
    }
    const double macs = double(nq) * double(n) * 128.0;
    const double g50 = macs / (r_exact.t.p50 / 1e3) / 1e9, gbest = macs / (r_exact.t.min / 1e3) / 1e9;
    std::printf("\nours exact: %.1f GMAC/s at p50, %.1f GMAC/s best batch", g50, gbest);
    if (peak > 0)
      std::printf(" = %.0f %% / %.0f %% of the measured peak (peak / ours = %.2fx / %.2fx)", 100.0 * g50 / peak,
                  100.0 * gbest / peak, peak / g50, peak / gbest);
    std::printf("\n\n");

    // Segments: voted winner exact vs hnsw, and recognition accuracy vs cutoff (exact).
    const float cutoffs[] = {100.f, 150.f, 200.f, 250.f};
    std::vector<std::size_t> correct(std::size(cutoffs), 0);
    std::vector<std::size_t> agree(efs.size(), 0);
    std::vector<double> t_exact, t_hnsw(0);
    std::vector<std::vector<double>> t_ef(efs.size());
    std::vector<search::Neighbour> ex(500), ap(500);
    for (const auto& seg : segments) {
      double cpu0 = thread_cpu_ms();
      exact.search(seg.desc.data(), 500, ex.data());
      t_exact.push_back(thread_cpu_ms() - cpu0);
      for (std::size_t c = 0; c < std::size(cutoffs); ++c)
        correct[c] +=
            winner(ex, object_of_row, cutoffs[c], std::uint32_t(db->object_count())) == std::int32_t(seg.truth);
      const std::int32_t w_exact = winner(ex, object_of_row, 150.f, std::uint32_t(db->object_count()));
      for (std::size_t e = 0; e < efs.size(); ++e) {
        hnsw->set_ef(efs[e]);
        cpu0 = thread_cpu_ms();
        hnsw->search(seg.desc.data(), 500, ap.data());
        t_ef[e].push_back(thread_cpu_ms() - cpu0);
        agree[e] += winner(ap, object_of_row, 150.f, std::uint32_t(db->object_count())) == w_exact;
      }
    }
    std::printf(
        "segments: %zu real query segments of 500 descriptors (%s)\n\n", segments.size(),
        smoke ? "smoke" : "Oxford img2..img6 x 8 sequences, 3 random 500-subsets each where available, + Ace_1");
    std::printf("| cutoff (exact) | correct object voted |\n|---:|---:|\n");
    for (std::size_t c = 0; c < std::size(cutoffs); ++c)
      std::printf("| %.0f | %zu/%zu (%.1f %%) |\n", double(cutoffs[c]), correct[c], segments.size(),
                  100.0 * double(correct[c]) / double(segments.size()));
    const Stats se = stats(t_exact);
    std::printf(
        "\n| index (cutoff 150) | winner = exact | p50 ms per segment | min ms | exact/this (p50) | exact/this (min) "
        "|\n"
        "|---|---:|---:|---:|---:|---:|\n");
    std::printf("| exact | - | %.2f | %.2f | 1 | 1 |\n", se.p50, se.min);
    for (std::size_t e = 0; e < efs.size(); ++e) {
      const Stats sh = stats(t_ef[e]);
      std::printf("| hnsw ef=%zu | %zu/%zu (%.1f %%) | %.2f | %.2f | %.1fx | %.1fx |\n", efs[e], agree[e],
                  segments.size(), 100.0 * double(agree[e]) / double(segments.size()), sh.p50, sh.min, se.p50 / sh.p50,
                  se.min / sh.min);
    }
    std::printf("\n");
  }
  std::printf("peak RSS: %.0f MB\n", double(peak_rss_kb()) / 1e3);
  return 0;
}
