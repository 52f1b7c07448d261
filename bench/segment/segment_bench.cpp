// bench_segment: per-frame cost of range segmentation + projection + rescaling, for the thesis' cameras
// (176x144 ToF + 1296x964 colour, synthetic posters at 2-5 m before a wall at 7 m) and for 640x480 + 640x480 (real
// PCL frame if the data is present, else synthetic). Reports p50/p99/max of wall and thread-CPU time, heap allocations
// per warmed-up frame (malloc family and operator new interposed below), the OpenCV building blocks the stage used to
// call against their allocation-free replacements (same data, same run), and our SIFT (single octave, on the rescaled
// segments, as the daemon runs it) on the same frame as the figure to compare with, OpenCV SIFT as a reference.
//   bench_segment [--smoke] [--frames N]
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "base/clock.hpp"
#include "segment/area_shrink.hpp"
#include "segment/binary_morphology.hpp"
#include "segment/external_boxes.hpp"
#include "segment/grey_area_shrink.hpp"
#include "segment/rescaler.hpp"
#include "segment/segmenter.hpp"
#include "segment/synthetic_scene.hpp"
#include "sift/sifter.hpp"
#include "support/counting_allocator.hpp"
#if RANGESIFT_BENCH_SIFT
#include <opencv2/features2d.hpp>
#endif
#if RANGESIFT_BENCH_IMGCODECS
#include <opencv2/imgcodecs.hpp>
#endif

// ---- allocation counting (tests/support/counting_allocator.hpp): count while `g_counting` is set on this thread ----
namespace {
thread_local bool g_counting = false;
std::atomic<std::uint64_t> g_allocs{0};
}  // namespace
void rangesift::testing::on_allocation(AllocKind) noexcept {
  if (g_counting) g_allocs.fetch_add(1, std::memory_order_relaxed);
}

namespace {

using namespace rangesift;
using namespace rangesift::segment;

bool g_outputs_differ = false;
// GreyAreaShrink (the rescaler's BGR -> grey down-scale) is OpenCV's pixels within one grey level (exact for
// whole-number factors; tests/segment/grey_area_shrink_test.cpp).
constexpr double kShrinkTolerance = 1;

struct Stats {
  std::vector<Nanos> v;
  void add(Nanos x) { v.push_back(x); }
  Nanos pct(double p) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    const auto i = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5);
    return v[std::min(i, v.size() - 1)];
  }
  std::string row(const char* name) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "| %-34s | %9.1f | %9.1f | %9.1f |", name, ns_to_us(pct(0.5)), ns_to_us(pct(0.99)),
                  ns_to_us(pct(1.0)));
    return buf;
  }
};

struct Scenario {
  std::string name;
  std::vector<cv::Mat> range;  // CV_16UC1 mm, cycled
  cv::Mat colour;
  SegmenterOptions options;
  Calibration calibration;
  RescaleOptions rescale;
};

std::vector<cv::Mat> synthetic_ranges(synthetic::Options o, int variants, cv::Mat* colour) {
  std::vector<cv::Mat> out;
  for (int i = 0; i < variants; ++i) {
    o.seed = 1000 + static_cast<std::uint32_t>(i);
    auto scene = synthetic::make_scene(o);
    out.push_back(scene.range_mm);
    if (i == 0 && colour) *colour = scene.colour;
  }
  return out;
}

Scenario thesis_scenario(int variants) {
  Scenario s;
  s.name = "176x144 ToF + 1296x964 colour (synthetic, 4 posters 2-5 m, wall 7 m)";
  synthetic::Options o;
  o.objects = {synthetic::Object{2000, 400, 500, -550, 0}, synthetic::Object{3000, 400, 600, -250, 0},
               synthetic::Object{4000, 500, 700, 450, 0}, synthetic::Object{5000, 800, 900, 1450, 0}};
  s.range = synthetic_ranges(o, variants, &s.colour);
  s.rescale.reference_distance_mm = 6000;  // every poster is down-scaled
  return s;
}

Scenario vga_scenario(int variants, bool pinhole) {
  Scenario s;
  const PinholeIntrinsics k{525, 525, 319.5, 239.5, 640, 480};
  if (pinhole) {
    // 25 mm baseline, like a Kinect's RGB/IR offset: every segment pixel is back-projected and re-projected.
    s.calibration = *make_pinhole(k, k, {1, 0, 0, 0, 1, 0, 0, 0, 1}, {-25, 0, 0});
  }
#if RANGESIFT_BENCH_IMGCODECS
  const std::string dir = std::string(RANGESIFT_DATA_DIR) + "/pcl_organized_rgbd/converted/";
  const cv::Mat range = cv::imread(dir + "five_people_depth_mm.png", cv::IMREAD_UNCHANGED);
  const cv::Mat colour = cv::imread(dir + "five_people_rgb.png", cv::IMREAD_COLOR);
  if (!range.empty() && !colour.empty() && range.type() == CV_16UC1) {
    s.name = std::string("640x480 + 640x480 (PCL five_people, real") + (pinhole ? ", pinhole projection)" : ")");
    s.colour = colour;
    s.options.ground_slope = 0.0015f;
    s.options.morph_open = 2;
    s.options.min_area_px = 400;
    s.range.push_back(range);
    return s;
  }
#endif
  s.name = std::string("640x480 + 640x480 (synthetic)") + (pinhole ? " pinhole" : "");
  synthetic::Options o;
  o.range_size = o.colour_size = {640, 480};
  o.range_fx = 525;
  o.objects = {synthetic::Object{2000, 400, 1200, -500, 0}, synthetic::Object{3000, 500, 1400, 300, 0},
               synthetic::Object{4500, 600, 1500, 1200, 0}};
  s.range = synthetic_ranges(o, variants, &s.colour);
  return s;
}

struct Outcome {
  double p50_total_us = 0;
  double p50_total_cpu_us = 0;
  std::size_t segments = 0;
  double allocs_per_frame = 0;
};

Outcome run(Scenario& sc, int frames, bool print) {
  Segmenter seg(sc.options, sc.calibration);
  Rescaler rescaler(sc.rescale);
  cv::Mat buffer;
  Stats seg_wall, seg_cpu, rs_wall, total_wall, total_cpu;
  std::uint64_t allocs = 0, seg_allocs = 0, alloc_frames = 0;
  std::size_t segments = 0;
  const int warmup = std::min(20, frames / 4 + 1);
  for (int f = 0; f < frames + warmup; ++f) {
    const cv::Mat& range = sc.range[static_cast<std::size_t>(f) % sc.range.size()];
    const bool measure = f >= warmup;
    const std::uint64_t a0 = g_allocs.load();
    g_counting = measure;
    const Nanos c0 = thread_cpu_ns();
    const Nanos t0 = monotonic_ns();
    auto r = seg.process(sc.colour.size(), RangeInput{range}, static_cast<std::uint64_t>(f), t0, t0);
    const Nanos t1 = monotonic_ns();
    const Nanos c1 = thread_cpu_ns();
    const std::uint64_t a1 = g_allocs.load();
    std::size_t n = 0;
    if (r) {
      for (const auto& s : *r) n += rescaler.process(sc.colour, s, buffer).has_value() ? 1 : 0;
    }
    const Nanos t2 = monotonic_ns();
    const Nanos c2 = thread_cpu_ns();
    g_counting = false;
    if (!measure) continue;
    allocs += g_allocs.load() - a0;
    seg_allocs += a1 - a0;
    ++alloc_frames;
    segments = r ? r->size() : 0;
    seg_wall.add(t1 - t0);
    seg_cpu.add(c1 - c0);
    rs_wall.add(t2 - t1);
    total_wall.add(t2 - t0);
    total_cpu.add(c2 - c0);
    (void)n;
  }
  Outcome out;
  out.p50_total_us = ns_to_us(total_wall.pct(0.5));
  out.p50_total_cpu_us = ns_to_us(total_cpu.pct(0.5));
  out.segments = segments;
  out.allocs_per_frame = alloc_frames ? static_cast<double>(allocs) / static_cast<double>(alloc_frames) : 0;
  if (print) {
    std::printf(
        "\n### %s\n%d frames, %zu segments per frame, heap allocations per warmed-up frame: %.1f (%.1f in "
        "segment+project, the rest in rescale)\n\n",
        sc.name.c_str(), frames, segments, out.allocs_per_frame,
        alloc_frames ? static_cast<double>(seg_allocs) / static_cast<double>(alloc_frames) : 0.0);
    std::printf("| %-34s | %9s | %9s | %9s |\n|%s|%s|%s|%s|\n", "stage (us)", "p50", "p99", "max",
                std::string(36, '-').c_str(), std::string(11, '-').c_str(), std::string(11, '-').c_str(),
                std::string(11, '-').c_str());
    std::printf("%s\n%s\n%s\n%s\n%s\n", seg_wall.row("segment+project (wall)").c_str(),
                seg_cpu.row("segment+project (thread CPU)").c_str(), rs_wall.row("rescale all segments (wall)").c_str(),
                total_wall.row("total (wall)").c_str(), total_cpu.row("total (thread CPU)").c_str());
  }
  return out;
}

// Old vs new in the same run, on the same data: the OpenCV calls the segment stage used to make (findContours +
// boundingRect per bin mask, morphologyEx open+close with the daemon's default radius 1, cvtColor + resize(INTER_AREA)
// per segment) against their allocation-free replacements (ExternalBoxes, BinaryMorphology, AreaShrink), each timed
// over one frame's worth of work, with the heap allocations each makes per frame. Outputs are compared too.
void old_vs_new(Scenario& sc, int reps) {
  Segmenter seg(sc.options, sc.calibration);
  auto r = seg.process(sc.colour.size(), RangeInput{sc.range[0]}, 0, 0, 0);
  std::vector<cv::Mat> masks;
  for (int b = 0; b < sc.options.bins; ++b) masks.push_back(seg.labels() == b);
  std::vector<cv::Rect> crops;
  if (r) {
    for (const auto& sg : *r) crops.push_back(sg.box_colour);
  }
  Rescaler scale_probe(sc.rescale);
  std::vector<std::vector<cv::Point>> contours;
  std::vector<cv::Rect> boxes_old, boxes_new;
  ExternalBoxes external;
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(3, 3));
  BinaryMorphology morph(kernel, kernel);
  AreaShrink shrink;
  GreyAreaShrink fused;
  fused.reserve(sc.colour.size());
  std::vector<cv::Mat> work(masks.size()), grey(crops.size()), small(crops.size());
  std::vector<cv::Mat> grey_new(crops.size()), small_new(crops.size()), small_fused(crops.size());
  for (std::size_t i = 0; i < crops.size(); ++i) {
    const float f = scale_probe.scale_for((*r)[i].median_range_mm);
    const cv::Size out(std::max(1, static_cast<int>(std::lround(crops[i].width * f))),
                       std::max(1, static_cast<int>(std::lround(crops[i].height * f))));
    grey_new[i].create(crops[i].size(), CV_8UC1);
    small_new[i].create(out, CV_8UC1);
    small_fused[i].create(out, CV_8UC1);
    small[i].create(out, CV_8UC1);
  }
  constexpr int kBlocks = 4;
  Stats t_old[kBlocks], t_new[kBlocks];
  std::uint64_t a_old[kBlocks] = {0, 0, 0, 0}, a_new[kBlocks] = {0, 0, 0, 0};
  bool same = true;
  auto timed = [](Stats& st, std::uint64_t& allocs, auto&& fn) {
    const std::uint64_t a0 = g_allocs.load();
    g_counting = true;
    const Nanos t0 = thread_cpu_ns();  // thread CPU: the shared machine's preemption does not count
    fn();
    const Nanos t1 = thread_cpu_ns();
    g_counting = false;
    allocs += g_allocs.load() - a0;
    st.add(t1 - t0);
  };
  for (int rep = 0; rep < reps + 1; ++rep) {  // the first round warms buffers up and is not kept
    Stats scratch;
    std::uint64_t ignore = 0;
    const bool keep = rep > 0;
    timed(keep ? t_old[0] : scratch, keep ? a_old[0] : ignore, [&] {
      boxes_old.clear();
      for (auto& m : masks) {
        cv::findContours(m, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
        for (const auto& c : contours) boxes_old.push_back(cv::boundingRect(c));
      }
    });
    timed(keep ? t_new[0] : scratch, keep ? a_new[0] : ignore, [&] {
      std::size_t n = 0;
      for (auto& m : masks) {
        external.find(m, boxes_new);
        for (std::size_t k = 0; k < boxes_new.size(); ++k, ++n)
          same &= n < boxes_old.size() && boxes_old[n] == boxes_new[k];
      }
      same &= n == boxes_old.size();
    });
    for (std::size_t i = 0; i < masks.size(); ++i) masks[i].copyTo(work[i]);
    timed(keep ? t_old[1] : scratch, keep ? a_old[1] : ignore, [&] {
      for (auto& m : work) {
        cv::morphologyEx(m, m, cv::MORPH_OPEN, kernel);
        cv::morphologyEx(m, m, cv::MORPH_CLOSE, kernel);
      }
    });
    std::vector<cv::Mat>& ref = work;
    std::vector<cv::Mat> ours(masks.size());
    for (std::size_t i = 0; i < masks.size(); ++i) masks[i].copyTo(ours[i]);
    timed(keep ? t_new[1] : scratch, keep ? a_new[1] : ignore, [&] {
      for (auto& m : ours) morph.apply(m);
    });
    for (std::size_t i = 0; i < masks.size(); ++i) same &= cv::countNonZero(ours[i] != ref[i]) == 0;
    timed(keep ? t_old[2] : scratch, keep ? a_old[2] : ignore, [&] {
      for (std::size_t i = 0; i < crops.size(); ++i) {
        cv::cvtColor(sc.colour(crops[i]), grey[i], cv::COLOR_BGR2GRAY);
        if (small[i].size() != crops[i].size()) cv::resize(grey[i], small[i], small[i].size(), 0, 0, cv::INTER_AREA);
      }
    });
    // New: grey conversion fused into the area shrink (GreyAreaShrink, what the rescaler runs now).
    timed(keep ? t_new[2] : scratch, keep ? a_new[2] : ignore, [&] {
      for (std::size_t i = 0; i < crops.size(); ++i) {
        if (small_fused[i].size() != crops[i].size()) fused.process(sc.colour(crops[i]), small_fused[i]);
      }
    });
    // The previous allocation-free version (SIMD grey conversion, then AreaShrink's float replica of OpenCV) against
    // the fused one: row 4 is "previous ours" vs "new ours".
    timed(keep ? t_old[3] : scratch, keep ? a_old[3] : ignore, [&] {
      for (std::size_t i = 0; i < crops.size(); ++i) {
        AreaShrink::bgr_to_grey(sc.colour(crops[i]), grey_new[i]);
        if (small_new[i].size() != crops[i].size()) shrink.shrink(grey_new[i], small_new[i]);
      }
    });
    for (std::size_t i = 0; i < crops.size(); ++i) {
      if (small[i].size() != crops[i].size()) {
        same &= cv::norm(small[i], small_fused[i], cv::NORM_INF) <= kShrinkTolerance;
        // The two-pass replica stays bit-exact on x86-64 (an FMA-contracting aarch64 OpenCV may differ by one).
        same &= cv::norm(small[i], small_new[i], cv::NORM_INF) <= kShrinkTolerance;
      }
    }
  }
  t_new[3].v = t_new[2].v;
  a_new[3] = a_new[2];
  const char* names[kBlocks] = {"contour boxes, all bins (CPU)", "open+close r=1, all bins (CPU)",
                                "grey+area shrink, all segs (CPU)", "  same, old = our 2-pass (CPU)"};
  std::printf(
      "\nold (OpenCV) vs new (ours), same data, same run (%d reps; outputs %s: contour boxes and morphology "
      "identical, grey+area shrink within 1 grey level):\n\n",
      reps, same ? "match" : "DIFFER");
  std::printf("| %-34s | %9s | %9s | %9s | %9s | %9s | %9s | %7s | %11s | %11s |\n", "building block (us)", "old p50",
              "old p99", "old max", "new p50", "new p99", "new max", "old/new", "old allocs", "new allocs");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (int k = 0; k < kBlocks; ++k) {
    const double o50 = ns_to_us(t_old[k].pct(0.5)), n50 = ns_to_us(t_new[k].pct(0.5));
    std::printf("| %-34s | %9.1f | %9.1f | %9.1f | %9.1f | %9.1f | %9.1f | %7.2f | %11.1f | %11.1f |\n", names[k], o50,
                ns_to_us(t_old[k].pct(0.99)), ns_to_us(t_old[k].pct(1.0)), n50, ns_to_us(t_new[k].pct(0.99)),
                ns_to_us(t_new[k].pct(1.0)), n50 > 0 ? o50 / n50 : 0.0,
                static_cast<double>(a_old[k]) / std::max(1, reps), static_cast<double>(a_new[k]) / std::max(1, reps));
  }
  if (!same) g_outputs_differ = true;
}

// The figure the stage is reported against: our SIFT as the daemon runs it (single octave, first_octave 0, on each
// rescaled segment), thread CPU per frame; OpenCV's cv::SIFT (whole frame and rescaled segments) as a reference row.
void sift_reference(Scenario& sc, int reps, double seg_p50_us) {
  Segmenter seg(sc.options, sc.calibration);
  Rescaler rescaler(sc.rescale);
  cv::Mat buffer;
  auto r = seg.process(sc.colour.size(), RangeInput{sc.range[0]}, 0, 0, 0);
  std::vector<cv::Mat> rescaled;
  if (r) {
    for (const auto& s : *r) {
      if (auto out = rescaler.process(sc.colour, s, buffer)) rescaled.push_back(out->image.clone());
    }
  }
  sift::SiftOptions so;
  so.first_octave = 0;
  so.octaves = 1;
  sift::Sifter ours(so);
  sift::Features features;
  Stats ours_segs;
  std::size_t kp_ours = 0;
  for (int i = 0; i < reps + 1; ++i) {  // the first round warms the Sifter's buffers up and is not kept
    Nanos acc = 0;
    kp_ours = 0;
    for (const auto& img : rescaled) {
      const Nanos t0 = thread_cpu_ns();
      const Status st = ours.process(img, features);
      acc += thread_cpu_ns() - t0;
      if (st) kp_ours += features.size();
    }
    if (i > 0) ours_segs.add(acc);
  }
  std::printf("\nSIFT on the same frame (thread CPU, one core; %zu rescaled segments):\n\n", rescaled.size());
  std::printf("| %-34s | %9s | %9s | %9s |\n|%s|%s|%s|%s|\n", "SIFT (us)", "p50", "p99", "max",
              std::string(36, '-').c_str(), std::string(11, '-').c_str(), std::string(11, '-').c_str(),
              std::string(11, '-').c_str());
  std::printf("%s\n", ours_segs.row("ours, 1 octave, rescaled segs").c_str());
#if RANGESIFT_BENCH_SIFT
  const int cv_reps = std::max(1, reps / 4);
  auto cv_sift = cv::SIFT::create();
  cv::Mat grey;
  cv::cvtColor(sc.colour, grey, cv::COLOR_BGR2GRAY);
  Stats full, segs;
  std::size_t kp_full = 0, kp_segs = 0;
  for (int i = 0; i < cv_reps; ++i) {
    std::vector<cv::KeyPoint> kp;
    cv::Mat desc;
    // Thread CPU time: with one OpenCV thread this is SIFT's own cost, unaffected by other load on the machine.
    Nanos t0 = thread_cpu_ns();
    cv_sift->detectAndCompute(grey, cv::noArray(), kp, desc);
    full.add(thread_cpu_ns() - t0);
    kp_full = kp.size();
    Nanos acc = 0;
    kp_segs = 0;
    for (const auto& img : rescaled) {
      t0 = thread_cpu_ns();
      cv_sift->detectAndCompute(img, cv::noArray(), kp, desc);
      acc += thread_cpu_ns() - t0;
      kp_segs += kp.size();
    }
    segs.add(acc);
  }
  std::printf("%s\n%s\n", full.row("OpenCV SIFT, whole frame").c_str(), segs.row("OpenCV SIFT, rescaled segs").c_str());
  std::printf("(keypoints: ours %zu in segments; OpenCV %zu whole frame, %zu in segments)\n", kp_ours, kp_full,
              kp_segs);
  std::printf(
      "segment+project+rescale thread-CPU p50 = %.1f %% of our single-octave SIFT on the rescaled segments (p50), "
      "%.3f %% of OpenCV SIFT on the whole frame\n",
      100.0 * seg_p50_us / ns_to_us(ours_segs.pct(0.5)), 100.0 * seg_p50_us / ns_to_us(full.pct(0.5)));
#else
  std::printf("(keypoints: ours %zu in segments)\n", kp_ours);
  std::printf(
      "segment+project+rescale thread-CPU p50 = %.1f %% of our single-octave SIFT on the rescaled segments (p50)\n",
      100.0 * seg_p50_us / ns_to_us(ours_segs.pct(0.5)));
#endif
}

}  // namespace

int main(int argc, char** argv) {
  bool smoke = false;
  int frames = 2000;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--smoke") == 0) {
      smoke = true;
    } else if (std::strcmp(argv[i], "--frames") == 0 && i + 1 < argc) {
      frames = std::atoi(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: bench_segment [--smoke] [--frames N]\n");
      return 2;
    }
  }
  if (smoke) frames = 20;
  // One core, as in the product's segment stage: OpenCV's own thread pool would otherwise spread resize/morphology
  // over the (shared) cores and make wall time meaningless.
  cv::setNumThreads(1);
  const int variants = smoke ? 2 : 8;
  std::vector<Scenario> scenarios{thesis_scenario(variants), vga_scenario(variants, false),
                                  vga_scenario(variants, true)};
  int rc = 0;
  for (std::size_t i = 0; i < scenarios.size(); ++i) {
    auto& sc = scenarios[i];
    const int n = i == 0 ? frames : std::max(10, frames / 4);
    const Outcome o = run(sc, n, true);
    if (o.segments == 0) {
      std::fprintf(stderr, "bench_segment: no segments in scenario '%s'\n", sc.name.c_str());
      rc = 1;
    }
    old_vs_new(sc, smoke ? 3 : 200);
    sift_reference(sc, smoke ? 1 : 20, o.p50_total_cpu_us);
  }
  if (g_outputs_differ) {
    std::fprintf(stderr, "bench_segment: the allocation-free building blocks differ from OpenCV's output\n");
    rc = 1;
  }
  return rc;
}
