// `rangesift sift`: keypoints and descriptors of one image with our SIFT, the median time per call, and optionally
// Lowe's ASCII .key file (read by VLFeat, Hess' SIFT and many tools) so anyone can check our output.
// Images are read through OpenCV imgcodecs when built with RANGESIFT_WITH_IMGCODECS; otherwise the verb reads
// binary PGM (P5) and PPM (P6) 8-bit files itself.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "base/clock.hpp"
#include "sift/sifter.hpp"
#include "tools/commands.hpp"

#if RANGESIFT_WITH_IMGCODECS
#include <opencv2/imgcodecs.hpp>
#endif

namespace rangesift::tools {
namespace {

struct SiftArgs {
  std::string image_path, resize, octaves = "all", out_path;
  sift::SiftOptions opt;
  int repeat = 1;
  bool json = false;
};

// Binary PGM/PPM, maxval <= 255. PPM is RGB on disk; returned as BGR like imread.
[[maybe_unused]] Result<cv::Mat> read_pnm(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(Errc::io, path + ": cannot open", errno);
  std::string magic;
  in >> magic;
  auto next_int = [&in]() -> long {
    in >> std::ws;
    while (in.peek() == '#') {
      std::string comment;
      std::getline(in, comment);
      in >> std::ws;
    }
    long v = -1;
    in >> v;
    return v;
  };
  if (magic != "P5" && magic != "P6") {
    return fail(Errc::unsupported, path + ": not a binary PGM/PPM (magic '" + magic + "'); this build reads only " +
                                       "P5/P6 (configure with RANGESIFT_WITH_IMGCODECS=ON for other formats)");
  }
  const long w = next_int(), h = next_int(), maxval = next_int();
  if (w <= 0 || h <= 0 || w > 65535 || h > 65535 || maxval <= 0 || maxval > 255) {
    return fail(Errc::bad_input, path + ": bad header (width " + std::to_string(w) + ", height " + std::to_string(h) +
                                     ", maxval " + std::to_string(maxval) + ")");
  }
  in.get();  // the single whitespace byte before the raster
  const int channels = magic == "P5" ? 1 : 3;
  cv::Mat img(static_cast<int>(h), static_cast<int>(w), channels == 1 ? CV_8UC1 : CV_8UC3);
  in.read(reinterpret_cast<char*>(img.data), static_cast<std::streamsize>(img.total() * img.elemSize()));
  if (!in) return fail(Errc::bad_input, path + ": truncated raster");
  if (channels == 3) cv::cvtColor(img, img, cv::COLOR_RGB2BGR);
  return img;
}

Result<cv::Mat> read_image(const std::string& path) {
  if (std::FILE* probe = std::fopen(path.c_str(), "rb")) {
    std::fclose(probe);
  } else {
    return fail(Errc::io, path + ": cannot open", errno);
  }
#if RANGESIFT_WITH_IMGCODECS
  cv::Mat img = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (img.empty()) return fail(Errc::bad_input, path + ": cannot read the image");
  if (img.depth() != CV_8U) return fail(Errc::unsupported, path + ": not an 8-bit image");
  if (img.channels() == 4) cv::cvtColor(img, img, cv::COLOR_BGRA2BGR);
  return img;
#else
  return read_pnm(path);
#endif
}

Status write_key(const std::string& path, const sift::Features& f) {
  std::FILE* file = std::fopen(path.c_str(), "w");
  if (!file) return fail(Errc::io, path + ": cannot create", errno);
  std::fprintf(file, "%zu %zu\n", f.size(), sift::kDescriptorBytes);
  for (std::size_t i = 0; i < f.size(); ++i) {
    const sift::Keypoint& k = f.keypoints[i];
    // Lowe's files give the orientation in (-pi, pi].
    double angle = k.angle;
    if (angle > std::numbers::pi) angle -= 2 * std::numbers::pi;
    std::fprintf(file, "%.2f %.2f %.2f %.3f", static_cast<double>(k.y), static_cast<double>(k.x),
                 static_cast<double>(k.sigma), angle);
    const auto d = f.descriptor(i);
    for (std::size_t j = 0; j < d.size(); ++j) std::fprintf(file, "%s%d", j % 20 == 0 ? "\n " : " ", d[j]);
    std::fprintf(file, "\n");
  }
  const bool ok = std::ferror(file) == 0;
  if (std::fclose(file) != 0 || !ok) return fail(Errc::io, path + ": write failed", errno);
  return {};
}

int run(SiftArgs a) {
  auto image = read_image(a.image_path);
  if (!image) {
    std::fprintf(stderr, "rangesift sift: %s\n", image.error().message().c_str());
    return 1;
  }
  cv::Mat img = *image;
  if (!a.resize.empty()) {
    int w = 0, h = 0;
    char extra = 0;
    if (std::sscanf(a.resize.c_str(), "%dx%d%c", &w, &h, &extra) != 2 || w <= 0 || h <= 0 || w > 65535 || h > 65535) {
      std::fprintf(stderr, "rangesift sift: --resize '%s': expected WxH, e.g. 640x480\n", a.resize.c_str());
      return 2;
    }
    cv::resize(img, img, cv::Size(w, h), 0, 0, w < img.cols ? cv::INTER_AREA : cv::INTER_LINEAR);
  }
  if (a.octaves == "all") {
    a.opt.octaves = 0;
  } else {
    try {
      std::size_t used = 0;
      a.opt.octaves = std::stoi(a.octaves, &used);
      if (used != a.octaves.size() || a.opt.octaves < 1) throw std::invalid_argument("bad");
    } catch (const std::exception&) {
      std::fprintf(stderr, "rangesift sift: --octaves '%s': expected a number >= 1 or 'all'\n", a.octaves.c_str());
      return 2;
    }
  }
  if (auto ok = sift::validate(a.opt); !ok) {
    std::fprintf(stderr, "rangesift sift: %s\n", ok.error().message().c_str());
    return 2;
  }
  sift::Sifter sifter(a.opt);
  sift::Features features;
  std::vector<double> ms;
  for (int r = 0; r < a.repeat; ++r) {
    const Nanos t0 = monotonic_ns();
    if (auto ok = sifter.process(img, features); !ok) {
      std::fprintf(stderr, "rangesift sift: %s: %s\n", a.image_path.c_str(), ok.error().message().c_str());
      return 1;
    }
    ms.push_back(ns_to_ms(monotonic_ns() - t0));
  }
  std::sort(ms.begin(), ms.end());
  const double median = ms[ms.size() / 2];
  const auto& t = sifter.last_timing();
  if (!a.out_path.empty()) {
    if (auto ok = write_key(a.out_path, features); !ok) {
      std::fprintf(stderr, "rangesift sift: --out %s\n", ok.error().message().c_str());
      return 1;
    }
  }
  if (a.json) {
    std::printf(
        "{\"image\": \"%s\", \"width\": %d, \"height\": %d, \"keypoints\": %zu, \"repeat\": %d, "
        "\"median_ms\": %.3f, \"last_split_ms\": {\"scale_space\": %.3f, \"detection\": %.3f, "
        "\"orientation\": %.3f, \"descriptors\": %.3f}}\n",
        a.image_path.c_str(), img.cols, img.rows, features.size(), a.repeat, median, ns_to_ms(t.scale_space),
        ns_to_ms(t.detection), ns_to_ms(t.orientation), ns_to_ms(t.descriptors));
  } else {
    std::printf("%s %dx%d: %zu keypoints, median %.3f ms per call over %d call(s)\n", a.image_path.c_str(), img.cols,
                img.rows, features.size(), median, a.repeat);
    std::printf("last call: scale space %.3f ms, detection %.3f ms, orientation %.3f ms, descriptors %.3f ms\n",
                ns_to_ms(t.scale_space), ns_to_ms(t.detection), ns_to_ms(t.orientation), ns_to_ms(t.descriptors));
  }
  return 0;
}

}  // namespace

void register_sift(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<SiftArgs>();
  auto* cmd = app.add_subcommand("sift", "SIFT keypoints and descriptors of one image (our implementation)");
  cmd->add_option("IMAGE", args->image_path, "image file (8-bit grey or colour)")->required();
  cmd->add_option("--resize", args->resize, "resize to WxH before SIFT");
  cmd->add_option("--first-octave", args->opt.first_octave, "-1 = up-sample x2 first, 0 = native, k = 1/2^k")
      ->capture_default_str();
  cmd->add_option("--octaves", args->octaves, "number of octaves or 'all'")->capture_default_str();
  cmd->add_option("--intervals", args->opt.intervals, "scale intervals per octave")->capture_default_str();
  cmd->add_option("--contrast", args->opt.contrast_threshold, "contrast threshold (OpenCV convention)")
      ->capture_default_str();
  cmd->add_option("--max-keypoints", args->opt.max_keypoints, "keep the strongest N (0 = all)")->capture_default_str();
  cmd->add_option("--threads", args->opt.threads, "worker threads (1 = the calling thread only)")
      ->capture_default_str();
  cmd->add_option("--repeat", args->repeat, "calls to time (median reported)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--out", args->out_path, "write Lowe's ASCII .key file");
  cmd->add_flag("--json", args->json, "print one JSON object");
  cmd->callback([args, &exit_code] { exit_code = run(*args); });
}

}  // namespace rangesift::tools
