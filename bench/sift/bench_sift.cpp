// Speed of our SIFT against OpenCV 4.6 cv::SIFT and VLFeat, measured side by side in one run, single-threaded.
// Prints a markdown table (p50 / p99 / max per call, ratios, our time split). `--smoke` runs 2 calls per case;
// `--ours-only` skips the references (development runs; the ratio column is then against ours full).
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <functional>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <utility>
#include <vector>

#include "base/clock.hpp"
#include "sift/kernels.hpp"
#include "sift/sifter.hpp"

extern "C" {
#include <vl/sift.h>
}

namespace {

using rangesift::monotonic_ns;
using rangesift::Nanos;
using rangesift::ns_to_ms;

struct Stats {
  double p50 = 0, p99 = 0, max = 0;
};

Stats stats(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  auto pct = [&](double p) { return v[std::min(v.size() - 1, static_cast<std::size_t>(p * (v.size() - 1) + 0.5))]; };
  return {pct(0.5), pct(0.99), v.back()};
}

// VLFeat driven like the issue asks: vl_sift_new(w, h, noctaves, 3 levels, o_min), OpenCV's contrast threshold
// (0.04 / 3 on the 0..1 scale), edge 10, a descriptor for every orientation. Returns the keypoint count.
int run_vlfeat(const cv::Mat& f32, int noctaves, int o_min) {
  VlSiftFilt* filt = vl_sift_new(f32.cols, f32.rows, noctaves, 3, o_min);
  vl_sift_set_peak_thresh(filt, 0.04 / 3);
  vl_sift_set_edge_thresh(filt, 10);
  int count = 0;
  float desc[128];
  if (vl_sift_process_first_octave(filt, f32.ptr<float>(0)) == VL_ERR_OK) {
    do {
      vl_sift_detect(filt);
      const VlSiftKeypoint* keys = vl_sift_get_keypoints(filt);
      for (int i = 0; i < vl_sift_get_nkeypoints(filt); ++i) {
        double angles[4];
        const int na = vl_sift_calc_keypoint_orientations(filt, angles, &keys[i]);
        for (int a = 0; a < na; ++a) {
          vl_sift_calc_keypoint_descriptor(filt, desc, &keys[i], angles[a]);
          ++count;
        }
      }
    } while (vl_sift_process_next_octave(filt) == VL_ERR_OK);
  }
  vl_sift_delete(filt);
  return count;
}

struct Case {
  Case(std::string n, std::function<int()> r) : name(std::move(n)), run(std::move(r)) {}
  std::string name;
  std::function<int()> run;         // returns keypoint count
  std::vector<double> ms, wall_ms;  // thread CPU time (robust on a shared machine) and wall time
  int keypoints = 0;
};

}  // namespace

int main(int argc, char** argv) {
  bool smoke = false, ours_only = false;
  int repeat = 21;
  std::string image_path = std::string(RANGESIFT_DATA_DIR) + "/oxford_affine/graf/img1.png";
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--smoke")) {
      smoke = true;
    } else if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc) {
      repeat = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--ours-only")) {
      ours_only = true;
    } else if (!std::strcmp(argv[i], "--image") && i + 1 < argc) {
      image_path = argv[++i];
    } else {
      std::fprintf(stderr, "usage: bench_sift [--smoke] [--ours-only] [--repeat N] [--image FILE]\n");
      return 2;
    }
  }
  if (smoke) repeat = 2;
  cv::setNumThreads(1);
  const cv::Mat photo = cv::imread(image_path, cv::IMREAD_GRAYSCALE);
  if (photo.empty()) {
    std::fprintf(stderr, "bench_sift: cannot read %s\n", image_path.c_str());
    return 1;
  }
  std::printf("image %s, SIMD target %s, %d calls per case, single thread\n\n", image_path.c_str(),
              rangesift::sift::simd_target_name(), repeat);
  std::printf("Times are thread CPU ms per call (the machine is shared; wall p50 alongside).\n\n");
  std::printf("| size | method | keypoints | p50 ms | p99 ms | max ms | wall p50 ms | OpenCV full / this |\n");
  std::printf("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |\n");

  std::vector<cv::Size> sizes = {{320, 240}, {640, 480}, {1296, 964}};
  if (smoke) sizes = {{320, 240}};
  std::vector<std::string> splits;
  for (cv::Size size : sizes) {
    cv::Mat img, half, f32;
    cv::resize(photo, img, size, 0, 0, cv::INTER_AREA);
    cv::resize(img, half, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
    img.convertTo(f32, CV_32F, 1.0 / 255.0);
    auto cv_sift = cv::SIFT::create();
    std::vector<cv::KeyPoint> kps;
    cv::Mat desc;
    rangesift::sift::SiftOptions full_opt, one_opt;
    one_opt.first_octave = 0;
    one_opt.octaves = 1;
    rangesift::sift::Sifter full(full_opt), one(one_opt);
    rangesift::sift::Features feats;
    rangesift::sift::Sifter::Timing full_split{}, one_split{};
    auto ours = [&](rangesift::sift::Sifter& s, rangesift::sift::Sifter::Timing& split) {
      if (!s.process(img, feats)) std::abort();
      const auto& t = s.last_timing();
      split.scale_space += t.scale_space;
      split.detection += t.detection;
      split.orientation += t.orientation;
      split.descriptors += t.descriptors;
      return static_cast<int>(feats.size());
    };
    std::vector<Case> cases;
    cases.emplace_back("OpenCV 4.6 full (x2 up-sampling)", [&] {
      cv_sift->detectAndCompute(img, cv::noArray(), kps, desc);
      return static_cast<int>(kps.size());
    });
    cases.emplace_back("OpenCV 4.6 full on half-size image", [&] {
      cv_sift->detectAndCompute(half, cv::noArray(), kps, desc);
      return static_cast<int>(kps.size());
    });
    cases.emplace_back("VLFeat all octaves, o_min 0", [&] { return run_vlfeat(f32, -1, 0); });
    cases.emplace_back("VLFeat single octave (noctaves 1, o_min 0)", [&] { return run_vlfeat(f32, 1, 0); });
    cases.emplace_back("ours full (first_octave -1, all)", [&] { return ours(full, full_split); });
    cases.emplace_back("ours single octave (first_octave 0, octaves 1)", [&] { return ours(one, one_split); });
    // Warm-up (buffers, caches), then interleaved rounds so machine noise hits every case alike.
    if (ours_only) cases.erase(cases.begin(), cases.begin() + 4);  // development runs: ratios are then vs ours full
    for (Case& c : cases) c.keypoints = c.run();
    full_split = one_split = {};
    for (int r = 0; r < repeat; ++r) {
      for (Case& c : cases) {
        const Nanos t0 = monotonic_ns(), c0 = rangesift::thread_cpu_ns();
        c.keypoints = c.run();
        c.ms.push_back(ns_to_ms(rangesift::thread_cpu_ns() - c0));
        c.wall_ms.push_back(ns_to_ms(monotonic_ns() - t0));
      }
    }
    const double cv_p50 = stats(cases[0].ms).p50;
    for (const Case& c : cases) {
      const Stats s = stats(c.ms);
      std::printf("| %dx%d | %s | %d | %.2f | %.2f | %.2f | %.2f | %.2f |\n", size.width, size.height, c.name.c_str(),
                  c.keypoints, s.p50, s.p99, s.max, stats(c.wall_ms).p50, cv_p50 / s.p50);
    }
    auto split_line = [&](const char* what, const rangesift::sift::Sifter::Timing& t) {
      const double n = repeat;
      char buf[256];
      const double total = ns_to_ms(t.scale_space + t.detection + t.orientation + t.descriptors) / 100.0;
      std::snprintf(buf, sizeof buf,
                    "| %dx%d | %s | %.2f (%.0f %%) | %.2f (%.0f %%) | %.2f (%.0f %%) | %.2f (%.0f %%) |", size.width,
                    size.height, what, ns_to_ms(t.scale_space) / n, ns_to_ms(t.scale_space) / total,
                    ns_to_ms(t.detection) / n, ns_to_ms(t.detection) / total, ns_to_ms(t.orientation) / n,
                    ns_to_ms(t.orientation) / total, ns_to_ms(t.descriptors) / n, ns_to_ms(t.descriptors) / total);
      splits.emplace_back(buf);
    };
    split_line("ours full", full_split);
    split_line("ours single octave", one_split);
    if (size == cv::Size(640, 480) && !ours_only) {
      const double one_p50 = stats(cases[5].ms).p50;
      std::printf(
          "\n640x480 single octave: %.2f ms = 1/%.1f of OpenCV full (target <= 1/16), %.1fx the ~2 ms bound, "
          "%.1fx faster than VLFeat single octave\n\n",
          one_p50, cv_p50 / one_p50, one_p50 / 2.0, stats(cases[3].ms).p50 / one_p50);
    }
  }
  std::printf(
      "\nTime split of our calls, mean wall ms per call (share of the total):\n\n| size | method | scale space | "
      "detection | orientation | descriptors |\n");
  std::printf("| --- | --- | ---: | ---: | ---: | ---: |\n");
  for (const auto& line : splits) std::printf("%s\n", line.c_str());
  return 0;
}
