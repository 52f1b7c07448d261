// `rangesift segment`: runs range segmentation and rescaling on one colour/range image pair and prints the segments;
// `--annotate` writes the colour image with boxes, SIDs and ranges drawn, for debugging segmentation by eye.
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "tools/commands.hpp"

extern char** environ;  // the daemon's environment overrides (RANGESIFT__...) apply here too

#if RANGESIFT_WITH_IMGCODECS
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "config/config.hpp"
#include "daemon/stage_options.hpp"
#include "db/database.hpp"
#include "segment/range_decode.hpp"
#include "segment/rescaler.hpp"
#include "segment/segmenter.hpp"
#endif

namespace rangesift::tools {

#if RANGESIFT_WITH_IMGCODECS
namespace {

struct SegmentArgs {
  std::string colour_path, range_path, unit = "mm", annotate_path, config_path;
  std::vector<double> linear;  // sx sy ox oy
  bool json = false, byteswap = false, upscale = false;
  segment::SegmenterOptions seg;
  float ref_distance_mm = 3000;
  // Options that, given on the command line, override the --config file's value (name -> copy into the options).
  std::vector<std::pair<CLI::Option*, void (*)(const SegmentArgs&, segment::SegmenterOptions&)>> seg_overrides;
  CLI::Option *ref_distance_opt = nullptr, *upscale_opt = nullptr;
};

// The daemon's settings from --config: the same parser and the same config -> stage conversion rangesiftd uses, so a
// segmentation debugged here is the one the daemon runs. Command-line options given explicitly still win.
struct Settings {
  segment::SegmenterOptions seg;
  segment::Calibration cal;
  segment::RescaleOptions rescale;
};

Result<Settings> settings_from_config(const SegmentArgs& a, cv::Size colour, cv::Size range) {
  auto cfg = config::load_file(a.config_path, environ);
  if (!cfg) return std::unexpected(cfg.error());
  const config::RuntimeParams p = config::runtime_params(*cfg);
  Settings s;
  s.seg = daemon::make_segmenter_options(*cfg, p);
  s.cal = daemon::make_calibration(*cfg, daemon::colocated_intrinsics(*cfg, camera::Role::colour, colour),
                                   daemon::colocated_intrinsics(*cfg, camera::Role::range, range));
  // rescale.reference_distance_mm = 0 means the database's, as in the daemon.
  if (p.reference_distance_mm > 0 || a.ref_distance_opt->count() > 0) {
    s.rescale = daemon::make_rescale_options(*cfg, p, db::Database{});
  } else {
    auto db = db::Database::open(cfg->search.database);
    if (!db) {
      return fail(Errc::bad_input,
                  a.config_path + ": rescale.reference_distance_mm = 0 takes the database's, but search.database " +
                      cfg->search.database + " cannot be read (" + db.error().message() + "); give --ref-distance");
    }
    s.rescale = daemon::make_rescale_options(*cfg, p, *db);
  }
  for (const auto& [opt, apply] : a.seg_overrides) {
    if (opt->count() > 0) apply(a, s.seg);
  }
  if (a.ref_distance_opt->count() > 0) s.rescale.reference_distance_mm = a.ref_distance_mm;
  if (a.upscale_opt->count() > 0) s.rescale.allow_upscale = true;
  return s;
}

// Distinct, saturated BGR colours per bin (readable on most images).
cv::Scalar bin_colour(int bin) {
  static const cv::Scalar kColours[] = {{0, 0, 255}, {0, 165, 255}, {0, 255, 255}, {0, 255, 0},   {255, 255, 0},
                                        {255, 0, 0}, {255, 0, 255}, {128, 0, 255}, {0, 128, 128}, {128, 128, 0}};
  return kColours[static_cast<std::size_t>(bin) % (sizeof kColours / sizeof kColours[0])];
}

struct Drawn {
  segment::Segment seg;
  float scale;
};

// Boxes first (largest underneath), then labels on top, each label moved down until it overlaps no earlier label, so
// that crowded scenes stay readable. Label: filled in the bin's colour, text black or white by brightness.
void annotate(cv::Mat& img, std::vector<Drawn> items) {
  std::sort(items.begin(), items.end(),
            [](const Drawn& a, const Drawn& b) { return a.seg.box_colour.area() > b.seg.box_colour.area(); });
  const int thick = std::max(2, img.cols / 400);
  for (const auto& d : items) {
    cv::rectangle(img, d.seg.box_colour, cv::Scalar(0, 0, 0), thick + 2);  // dark outline: visible on bright areas
    cv::rectangle(img, d.seg.box_colour, bin_colour(d.seg.bin), thick);
  }
  const double font = std::max(0.4, img.cols / 1600.0);
  std::vector<cv::Rect> placed;
  for (const auto& d : items) {
    const auto& s = d.seg;
    char label[96];
    std::snprintf(label, sizeof label, "#%llu %.2fm b%d x%.2f", static_cast<unsigned long long>(s.sid),
                  static_cast<double>(s.median_range_mm) / 1000.0, s.bin, static_cast<double>(d.scale));
    int base = 0;
    const cv::Size ts = cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, font, 1, &base);
    cv::Rect r(s.box_colour.x, s.box_colour.y - ts.height - base - 4, ts.width + 6, ts.height + base + 4);
    if (r.y < 0) r.y = s.box_colour.y;  // no room above the box: inside its top edge
    r.x = std::clamp(r.x, 0, std::max(0, img.cols - r.width));
    for (int tries = 0; tries < 40; ++tries) {
      const bool clash =
          std::any_of(placed.begin(), placed.end(), [&](const cv::Rect& p) { return (p & r).area() > 0; });
      if (!clash) break;
      r.y += r.height;
      if (r.y + r.height > img.rows) r.y = 0;
    }
    placed.push_back(r);
    const cv::Scalar c = bin_colour(s.bin);
    const bool bright = 0.114 * c[0] + 0.587 * c[1] + 0.299 * c[2] > 128;
    cv::rectangle(img, r, c, cv::FILLED);
    cv::rectangle(img, r, cv::Scalar(0, 0, 0), 1);
    cv::putText(img, label, cv::Point(r.x + 3, r.y + ts.height + 2), cv::FONT_HERSHEY_SIMPLEX, font,
                bright ? cv::Scalar(0, 0, 0) : cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
}

int run(const SegmentArgs& a) {
  const cv::Mat colour = cv::imread(a.colour_path, cv::IMREAD_COLOR);
  if (colour.empty()) {
    std::fprintf(stderr, "rangesift segment: --color %s: cannot read the image\n", a.colour_path.c_str());
    return 1;
  }
  const cv::Mat raw = cv::imread(a.range_path, cv::IMREAD_UNCHANGED);
  if (raw.empty()) {
    std::fprintf(stderr, "rangesift segment: --range %s: cannot read the image\n", a.range_path.c_str());
    return 1;
  }
  auto unit = segment::parse_range_unit(a.unit);
  if (!unit) {
    std::fprintf(stderr, "rangesift segment: --range-unit: %s\n", unit.error().message().c_str());
    return 1;
  }
  auto decoded = segment::decode_range(raw, *unit, a.byteswap);
  if (!decoded) {
    std::fprintf(stderr, "rangesift segment: --range %s: %s\n", a.range_path.c_str(),
                 decoded.error().message().c_str());
    return 1;
  }
  segment::Calibration cal;
  segment::SegmenterOptions seg_options = a.seg;
  segment::RescaleOptions ropt{.reference_distance_mm = a.ref_distance_mm, .allow_upscale = a.upscale};
  if (!a.config_path.empty()) {
    auto st = settings_from_config(a, colour.size(), decoded->range.size());
    if (!st) {
      std::fprintf(stderr, "rangesift segment: --config %s\n", st.error().message().c_str());
      return 1;
    }
    seg_options = st->seg;
    cal = st->cal;
    ropt = st->rescale;
  }
  if (!a.linear.empty()) {
    if (a.linear.size() != 4) {
      std::fprintf(stderr, "rangesift segment: --linear needs 4 numbers SX,SY,OX,OY (got %zu)\n", a.linear.size());
      return 1;
    }
    auto lin = segment::make_linear(a.linear[0], a.linear[1], a.linear[2], a.linear[3]);
    if (!lin) {
      std::fprintf(stderr, "rangesift segment: --linear: %s\n", lin.error().message().c_str());
      return 1;
    }
    cal = *lin;
  }
  if (auto s = segment::validate(seg_options); !s) {
    std::fprintf(stderr, "rangesift segment: %s\n", s.error().message().c_str());
    return 1;
  }
  if (auto s = segment::validate(cal, colour.size(), decoded->range.size()); !s) {
    std::fprintf(stderr, "rangesift segment: %s%s\n", a.config_path.empty() ? "" : (a.config_path + ": ").c_str(),
                 s.error().message().c_str());
    return 1;
  }
  if (auto s = segment::validate(ropt); !s) {
    std::fprintf(stderr, "rangesift segment: --ref-distance: %s\n", s.error().message().c_str());
    return 1;
  }
  segment::Segmenter segmenter(seg_options, cal);
  segment::Rescaler rescaler(ropt);
  auto segs = segmenter.process(colour.size(), segment::RangeInput{decoded->range, decoded->unit_mm}, 1, 0, 0);
  if (!segs) {
    std::fprintf(stderr, "rangesift segment: %s: %s\n", a.range_path.c_str(), segs.error().message().c_str());
    return 1;
  }
  cv::Mat annotated = a.annotate_path.empty() ? cv::Mat() : colour.clone();
  std::vector<Drawn> drawn;
  cv::Mat buffer;
  if (a.json) {
    std::printf(
        "{\"colour\": {\"width\": %d, \"height\": %d}, \"range\": {\"width\": %d, \"height\": %d}, "
        "\"bins\": %d, \"calibration\": \"%s\", \"reference_distance_mm\": %.1f, \"segments\": [",
        colour.cols, colour.rows, decoded->range.cols, decoded->range.rows, seg_options.bins,
        std::string(segment::to_string(cal.mode)).c_str(), static_cast<double>(ropt.reference_distance_mm));
  } else {
    std::printf("%zu segment(s); colour %dx%d, range %dx%d\n", segs->size(), colour.cols, colour.rows,
                decoded->range.cols, decoded->range.rows);
    std::printf("%4s %3s %9s %8s %-22s %-20s %6s %s\n", "sid", "bin", "median_mm", "pixels", "box_colour x,y,w,h",
                "box_range x,y,w,h", "scale", "rescaled");
  }
  bool first = true;
  for (const auto& s : *segs) {
    auto rs = rescaler.process(colour, s, buffer);
    const float scale = rs ? rs->scale : rescaler.scale_for(s.median_range_mm);
    const cv::Size out = rs ? rs->image.size() : cv::Size();
    if (a.json) {
      std::printf(
          "%s\n  {\"sid\": %llu, \"bin\": %d, \"median_range_mm\": %.1f, \"pixel_count\": %u, "
          "\"box_colour\": [%d, %d, %d, %d], \"box_range\": [%d, %d, %d, %d], \"scale\": %.4f, "
          "\"rescaled\": [%d, %d]%s%s%s}",
          first ? "" : ",", static_cast<unsigned long long>(s.sid), s.bin, static_cast<double>(s.median_range_mm),
          s.pixel_count, s.box_colour.x, s.box_colour.y, s.box_colour.width, s.box_colour.height, s.box_range.x,
          s.box_range.y, s.box_range.width, s.box_range.height, static_cast<double>(scale), out.width, out.height,
          rs ? "" : ", \"rescale_error\": \"", rs ? "" : rs.error().what().c_str(), rs ? "" : "\"");
    } else {
      char bc[32], br[32];
      std::snprintf(bc, sizeof bc, "%d,%d,%d,%d", s.box_colour.x, s.box_colour.y, s.box_colour.width,
                    s.box_colour.height);
      std::snprintf(br, sizeof br, "%d,%d,%d,%d", s.box_range.x, s.box_range.y, s.box_range.width, s.box_range.height);
      std::printf(
          "%4llu %3d %9.0f %8u %-22s %-20s %6.3f %s\n", static_cast<unsigned long long>(s.sid), s.bin,
          static_cast<double>(s.median_range_mm), s.pixel_count, bc, br, static_cast<double>(scale),
          rs ? (std::to_string(out.width) + "x" + std::to_string(out.height)).c_str() : rs.error().what().c_str());
    }
    first = false;
    if (!annotated.empty()) drawn.push_back({s, scale});
  }
  if (a.json) std::printf("%s]}\n", segs->empty() ? "" : "\n");
  if (!annotated.empty()) {
    annotate(annotated, std::move(drawn));
    bool ok = false;
    try {
      ok = cv::imwrite(a.annotate_path, annotated);
    } catch (const cv::Exception& e) {
      std::fprintf(stderr, "rangesift segment: --annotate %s: %s\n", a.annotate_path.c_str(), e.what());
      return 1;
    }
    if (!ok) {
      std::fprintf(stderr, "rangesift segment: --annotate %s: cannot write the image\n", a.annotate_path.c_str());
      return 1;
    }
  }
  return 0;
}

}  // namespace
#endif

void register_segment(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("segment", "segment one colour/range image pair by range and print the segments");
#if RANGESIFT_WITH_IMGCODECS
  auto args = std::make_shared<SegmentArgs>();
  cmd->add_option("--color,--colour", args->colour_path, "colour image file (any format OpenCV reads)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--range", args->range_path,
                  "range image file: 16-bit PNG counts, 8-bit/16-bit disparity, or 32-bit float metres")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--range-unit", args->unit,
                  "mm | m | counts:MM_PER_COUNT (e.g. counts:0.2 for TUM) | disparity:K (range_mm = K / value)")
      ->capture_default_str();
  cmd->add_flag("--byteswap", args->byteswap, "swap the bytes of 16-bit range values (NYU Depth v2 raw PGM)");
  // Each segmentation option also overrides the --config file's value when given.
  using Apply = void (*)(const SegmentArgs&, segment::SegmenterOptions&);
  auto seg_option = [&](const char* name, auto& field, const char* help, Apply apply) {
    CLI::Option* o = cmd->add_option(name, field, help)->capture_default_str();
    args->seg_overrides.emplace_back(o, apply);
  };
  seg_option("--bins", args->seg.bins, "number of equal range bins",
             [](const SegmentArgs& a, segment::SegmenterOptions& o) { o.bins = a.seg.bins; });
  seg_option("--min-range", args->seg.min_range_mm, "lower end of the binned range, mm",
             [](const SegmentArgs& a, segment::SegmenterOptions& o) { o.min_range_mm = a.seg.min_range_mm; });
  seg_option("--max-range", args->seg.max_range_mm, "upper end of the binned range, mm",
             [](const SegmentArgs& a, segment::SegmenterOptions& o) { o.max_range_mm = a.seg.max_range_mm; });
  seg_option("--ignore-beyond", args->seg.ignore_beyond_mm, "never segment pixels farther than this, mm (0 = off)",
             [](const SegmentArgs& a, segment::SegmenterOptions& o) { o.ignore_beyond_mm = a.seg.ignore_beyond_mm; });
  seg_option("--max-area", args->seg.max_area_fraction, "largest segment box as a fraction of the image",
             [](const SegmentArgs& a, segment::SegmenterOptions& o) { o.max_area_fraction = a.seg.max_area_fraction; });
  seg_option("--min-area", args->seg.min_area_px, "smallest segment, range pixels",
             [](const SegmentArgs& a, segment::SegmenterOptions& o) { o.min_area_px = a.seg.min_area_px; });
  seg_option("--merge-gap", args->seg.merge_gap_mm, "merge adjacent-bin parts whose medians differ <= this, mm",
             [](const SegmentArgs& a, segment::SegmenterOptions& o) { o.merge_gap_mm = a.seg.merge_gap_mm; });
  seg_option("--morph-open", args->seg.morph_open, "opening radius against speckle, range px (0 = off)",
             [](const SegmentArgs& a, segment::SegmenterOptions& o) { o.morph_open = a.seg.morph_open; });
  seg_option("--morph-close", args->seg.morph_close, "closing radius, range px (0 = off)",
             [](const SegmentArgs& a, segment::SegmenterOptions& o) { o.morph_close = a.seg.morph_close; });
  seg_option("--ground-slope", args->seg.ground_slope,
             "drop floor-like pixels whose range grows upward by more than this fraction per row (0 = off)",
             [](const SegmentArgs& a, segment::SegmenterOptions& o) { o.ground_slope = a.seg.ground_slope; });
  cmd->add_option("--linear", args->linear,
                  "linear calibration SX,SY,OX,OY: colour = S * range + O (default: "
                  "co-located cameras with the same field of view, or the --config's)")
      ->delimiter(',')
      ->expected(4);
  cmd->add_option("-c,--config", args->config_path,
                  "take the segment, rescale and calibration settings from this daemon configuration (the same "
                  "parser rangesiftd uses); options given here override single values")
      ->check(CLI::ExistingFile);
  args->ref_distance_opt =
      cmd->add_option("--ref-distance", args->ref_distance_mm, "database reference distance for rescaling, mm")
          ->capture_default_str();
  args->upscale_opt =
      cmd->add_flag("--upscale", args->upscale, "allow up-scaling segments farther than the reference distance");
  cmd->add_flag("--json", args->json, "print JSON instead of a table");
  cmd->add_option("--annotate", args->annotate_path, "write the colour image with boxes, SIDs and ranges drawn");
  cmd->callback([args, &exit_code] { exit_code = run(*args); });
#else
  cmd->callback([&exit_code] {
    std::fprintf(stderr, "rangesift segment: this build has no image-file support (RANGESIFT_WITH_IMGCODECS=OFF)\n");
    exit_code = 1;
  });
#endif
}

}  // namespace rangesift::tools
