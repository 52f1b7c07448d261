#include "record/image_files.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <regex>
#include <sstream>
#include <vector>

#include "record/reader.hpp"
#include "record/writer.hpp"

namespace rangesift::record {
namespace fs = std::filesystem;

namespace {

std::string numbered(std::uint64_t n, const std::string& suffix) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06llu", static_cast<unsigned long long>(n));
  return buf + suffix;
}

Status write_png(const fs::path& path, const cv::Mat& m) {
  try {
    if (!cv::imwrite(path.string(), m)) return fail(Errc::io, path.string() + ": cannot write PNG");
  } catch (const cv::Exception& e) {
    return fail(Errc::io, path.string() + ": " + e.what());
  }
  return {};
}

// A 16-bit millimetre image from a range record (other units converted, saturating; float metres too). A record's
// pixels need not be aligned for their type in the file, so a misaligned view is copied (bytewise) before any
// arithmetic reads it as 16- or 32-bit values.
cv::Mat range_mm(const FrameView& f) {
  auto* p = const_cast<std::byte*>(f.image.data());
  const bool aligned = reinterpret_cast<std::uintptr_t>(p) % alignof(float) == 0;
  if (f.meta.format == PixelFormat::range_f32) {
    cv::Mat m(f.meta.height, f.meta.width, CV_32F, p);
    cv::Mat out;
    (aligned ? m : m.clone()).convertTo(out, CV_16U, 1000.0);
    return out;
  }
  cv::Mat m(f.meta.height, f.meta.width, CV_16U, p);
  if (f.meta.range_unit_mm == 1.0f) return m.clone();
  if (!aligned) m = m.clone();
  cv::Mat out;
  m.convertTo(out, CV_16U, f.meta.range_unit_mm);
  return out;
}

cv::Mat colour_mat(const FrameView& f) {
  auto* p = const_cast<std::byte*>(f.image.data());
  switch (f.meta.format) {
    case PixelFormat::grey8:
      return cv::Mat(f.meta.height, f.meta.width, CV_8U, p).clone();
    case PixelFormat::rgb8: {
      cv::Mat bgr;
      cv::Mat rgb(f.meta.height, f.meta.width, CV_8UC3, p);
      // Swap channels by hand: imgproc is not a tool dependency here.
      bgr = rgb.clone();
      for (int y = 0; y < bgr.rows; ++y) {
        auto* row = bgr.ptr<cv::Vec3b>(y);
        for (int x = 0; x < bgr.cols; ++x) std::swap(row[x][0], row[x][2]);
      }
      return bgr;
    }
    default:
      return cv::Mat(f.meta.height, f.meta.width, CV_8UC3, p).clone();
  }
}

double json_number(const std::string& text, const std::string& key) {
  std::smatch m;
  const std::regex re("\"" + key + "\"\\s*:\\s*([-0-9.eE+]+)");
  if (std::regex_search(text, m, re)) return std::stod(m[1].str());
  return 0.0;
}

struct Pair {
  fs::path colour, depth, info;
};

}  // namespace

Result<ExportReport> export_pngs(const std::string& recording, const std::string& dir) {
  auto reader = Reader::open(recording);
  if (!reader) return std::unexpected(reader.error());
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return fail(Errc::io, dir + ": " + ec.message());
  const auto& hdr = (*reader)->header();
  const StreamInfo* colour = nullptr;
  const StreamInfo* range = nullptr;
  for (const auto& s : hdr.streams) {
    if (s.role == StreamRole::colour && colour == nullptr) colour = &s;
    if (s.role == StreamRole::range && range == nullptr) range = &s;
  }
  {
    std::ofstream info(fs::path(dir) / "info.txt");
    info << "exported from " << recording << "\nsource: " << hdr.source << "\n";
    for (const auto& s : hdr.streams) {
      info << "stream " << s.id << " '" << s.name << "' " << to_string(s.role) << " " << pixel_format_name(s.format)
           << " " << s.width << "x" << s.height << " fx " << s.intrinsics.fx << " fy " << s.intrinsics.fy << " cx "
           << s.intrinsics.cx << " cy " << s.intrinsics.cy << "\n";
    }
    info << "range images: 16-bit millimetres, 0 = no return\n";
  }
  ExportReport report;
  std::uint64_t colour_n = 0, range_n = 0;
  FrameView f;
  ParseStatus s;
  while ((s = (*reader)->next(f)) == ParseStatus::ok) {
    fs::path out;
    cv::Mat img;
    const bool is_range = f.meta.format == PixelFormat::range_u16 || f.meta.format == PixelFormat::range_f32;
    if (colour != nullptr && f.meta.stream_id == colour->id) {
      out = fs::path(dir) / numbered(colour_n++, "_rgb.png");
      img = colour_mat(f);
    } else if (range != nullptr && f.meta.stream_id == range->id) {
      out = fs::path(dir) / numbered(range_n++, "_depth_mm.png");
      img = range_mm(f);
    } else {
      const auto* st = hdr.find(f.meta.stream_id);
      out = fs::path(dir) / numbered(f.index, "_" + st->name + ".png");
      img = is_range ? range_mm(f) : colour_mat(f);
    }
    if (auto w = write_png(out, img); !w) return std::unexpected(w.error());
    ++report.images;
  }
  report.pairs = std::min(colour_n, range_n);
  if (s != ParseStatus::end) report.damage = (*reader)->message();
  return report;
}

Result<ImportReport> import_pngs(const std::string& dir, const std::string& recording, const ImportOptions& options) {
  if (!fs::is_directory(dir)) return fail(Errc::not_found, dir + ": not a directory");
  if (!(options.fps > 0)) return fail(Errc::invalid_argument, "--fps must be > 0");
  if (!(options.depth_unit_mm > 0)) return fail(Errc::invalid_argument, "--depth-unit-mm must be > 0");
  std::vector<Pair> pairs;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    const std::string suffix = "_rgb.png";
    if (name.size() > suffix.size() && name.ends_with(suffix)) {
      const std::string stem = name.substr(0, name.size() - suffix.size());
      Pair p{e.path(), fs::path(dir) / (stem + "_depth_mm.png"), fs::path(dir) / (stem + "_info.json")};
      if (!fs::exists(p.depth)) return fail(Errc::not_found, p.colour.string() + ": no matching " + p.depth.string());
      pairs.push_back(p);
    }
  }
  if (pairs.empty() && fs::is_directory(fs::path(dir) / "color") && fs::is_directory(fs::path(dir) / "depth")) {
    for (const auto& e : fs::directory_iterator(fs::path(dir) / "color")) {
      fs::path depth = fs::path(dir) / "depth" / e.path().filename().replace_extension(".png");
      if (fs::exists(depth)) pairs.push_back({e.path(), depth, {}});
    }
  }
  if (pairs.empty()) {
    return fail(Errc::not_found, dir + ": no image pairs (<name>_rgb.png + <name>_depth_mm.png, or color/ + depth/)");
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.colour < b.colour; });

  auto load = [](const fs::path& p, int flags) -> Result<cv::Mat> {
    cv::Mat m;
    try {
      m = cv::imread(p.string(), flags);
    } catch (const cv::Exception& e) {
      return fail(Errc::bad_input, p.string() + ": " + e.what());
    }
    if (m.empty()) return fail(Errc::bad_input, p.string() + ": cannot read image");
    return m;
  };
  auto first = load(pairs[0].colour, cv::IMREAD_COLOR);
  if (!first) return std::unexpected(first.error());
  const int w = first->cols, h = first->rows;

  RecordingHeader hdr;
  StreamInfo colour;
  colour.id = 0;
  colour.role = StreamRole::colour;
  colour.format = PixelFormat::bgr8;
  colour.width = w;
  colour.height = h;
  colour.name = "colour";
  if (!pairs[0].info.empty() && fs::exists(pairs[0].info)) {
    std::ifstream in(pairs[0].info);
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string text = ss.str();
    colour.intrinsics = {json_number(text, "fx"), json_number(text, "fy"), json_number(text, "cx"),
                         json_number(text, "cy")};
    colour.calibration = text;
  }
  StreamInfo range = colour;
  range.id = 1;
  range.role = StreamRole::range;
  range.format = PixelFormat::range_u16;
  range.name = "range";
  range.range_unit_mm = static_cast<float>(options.depth_unit_mm);
  range.range_invalid_high = 0xffff;
  hdr.streams = {colour, range};
  hdr.config_text = options.config_text;
  hdr.source = "rangesift import " + dir;
  hdr.created_unix_ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
  auto writer = Writer::create(recording, hdr);
  if (!writer) return std::unexpected(writer.error());
  const auto period = static_cast<Nanos>(1e9 / options.fps);
  ImportReport report{0, w, h};
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    auto c = load(pairs[i].colour, cv::IMREAD_COLOR);
    if (!c) return std::unexpected(c.error());
    auto d = load(pairs[i].depth, cv::IMREAD_UNCHANGED);
    if (!d) return std::unexpected(d.error());
    if (c->cols != w || c->rows != h || d->cols != w || d->rows != h) {
      return fail(Errc::bad_input, pairs[i].colour.string() + ": size differs from the first pair (" +
                                       std::to_string(w) + "x" + std::to_string(h) + ")");
    }
    if (d->type() != CV_16UC1) {
      return fail(Errc::bad_input, pairs[i].depth.string() + ": depth image is not 16-bit single channel");
    }
    const Nanos t = static_cast<Nanos>(i) * period;
    FrameRecord rc;
    rc.stream_id = 0;
    rc.format = PixelFormat::bgr8;
    rc.width = w;
    rc.height = h;
    rc.frame_id = i;
    rc.t_capture_ns = t;
    rc.t_dequeue_ns = t;
    if (auto s = (*writer)->append(rc, {reinterpret_cast<const std::byte*>(c->data), c->total() * c->elemSize()},
                                   c->step[0]);
        !s) {
      return std::unexpected(s.error());
    }
    FrameRecord rr = rc;
    rr.stream_id = 1;
    rr.format = PixelFormat::range_u16;
    rr.range_unit_mm = static_cast<float>(options.depth_unit_mm);
    rr.t_capture_ns = t + 1000;  // range just after its colour frame: the fuser pairs them as recorded
    rr.t_dequeue_ns = rr.t_capture_ns;
    if (auto s = (*writer)->append(rr, {reinterpret_cast<const std::byte*>(d->data), d->total() * d->elemSize()},
                                   d->step[0]);
        !s) {
      return std::unexpected(s.error());
    }
    ++report.pairs;
  }
  if (auto s = (*writer)->close(); !s) return std::unexpected(s.error());
  return report;
}

}  // namespace rangesift::record
