#include "tools/object_images.hpp"

#include <toml++/toml.h>

#include <filesystem>

#if RANGESIFT_WITH_IMGCODECS
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#endif

#include "config/toml_guard.hpp"
#include "db/sift_params.hpp"

namespace rangesift::tools {

namespace fs = std::filesystem;

Result<db::OctaveMode> parse_octaves(const std::string& text) {
  if (text == "1" || text == "single") return db::OctaveMode::single;
  if (text == "all" || text == "multi") return db::OctaveMode::multi;
  return fail(Errc::invalid_argument, "octaves '" + text + "': expected 1 or all");
}

db::BuildParams build_params_for(db::OctaveMode mode, int first_octave) {
  sift::SiftOptions o;
  o.first_octave = first_octave;
  o.octaves = mode == db::OctaveMode::single ? 1 : 0;
  return db::build_params_of(o);
}

sift::SiftOptions sift_options_for(db::OctaveMode mode, const db::BuildParams& p) {
  sift::SiftOptions o;
  o.first_octave = p.first_octave;
  o.octaves = mode == db::OctaveMode::single ? 1 : p.octaves;
  if (p.intervals > 0) o.intervals = p.intervals;
  if (p.sigma > 0) o.sigma = p.sigma;
  if (p.contrast_threshold > 0) o.contrast_threshold = p.contrast_threshold;
  if (p.edge_threshold > 0) o.edge_threshold = p.edge_threshold;
  return o;
}

double rescale_factor(float image_mm, float reference_mm, bool allow_upscale) {
  if (image_mm <= 0 || reference_mm <= 0) return 1.0;
  // Apparent size ~ 1 / distance: an image taken nearer than the reference shows the object larger -> shrink it.
  const double f = double(image_mm) / double(reference_mm);
  return allow_upscale ? f : std::min(1.0, f);
}

Result<Manifest> read_manifest(const std::string& path) {
  auto parsed = config::parse_toml_file(path, "manifest");
  if (!parsed) return std::unexpected(parsed.error());
  const toml::table& root = *parsed;
  const fs::path base = fs::path(path).parent_path();
  auto where = [&](const toml::node& n) { return path + ":" + std::to_string(n.source().begin.line); };
  Manifest m;
  if (const auto* d = root.get("reference_distance_mm")) {
    const auto v = d->value<double>();
    if (!v || *v < 0) return fail(Errc::bad_input, where(*d) + ": reference_distance_mm must be a number >= 0");
    m.reference_distance_mm = static_cast<float>(*v);
  }
  if (const auto* o = root.get("octaves")) {
    if (auto s = o->value<std::string>()) {
      m.octaves = *s;
    } else if (auto i = o->value<std::int64_t>()) {
      m.octaves = std::to_string(*i);
    } else {
      return fail(Errc::bad_input, where(*o) + ": octaves must be 1 or \"all\"");
    }
  }
  const auto* objects = root.get_as<toml::array>("object");
  if (objects == nullptr || objects->empty())
    return fail(Errc::bad_input, path + ": no [[object]] tables (each needs name and image)");
  for (const toml::node& node : *objects) {
    const auto* t = node.as_table();
    if (t == nullptr) return fail(Errc::bad_input, where(node) + ": object must be a table");
    ObjectSpec spec;
    spec.where = where(node);
    const auto name = (*t)["name"].value<std::string>();
    if (!name || name->empty()) return fail(Errc::bad_input, spec.where + ": object needs a non-empty string 'name'");
    spec.name = *name;
    const auto image = (*t)["image"].value<std::string>();
    if (!image || image->empty())
      return fail(Errc::bad_input, spec.where + ": object '" + spec.name + "' needs a string 'image'");
    spec.image_as_written = *image;
    spec.image = fs::path(*image).is_absolute() ? *image : (base / *image).string();
    if (const auto* d = t->get("distance_mm")) {
      const auto v = d->value<double>();
      if (!v || *v <= 0)
        return fail(Errc::bad_input, where(*d) + ": object '" + spec.name + "': distance_mm must be a number > 0");
      spec.distance_mm = static_cast<float>(*v);
    }
    if (const auto* c = t->get("crop")) {
      const auto* arr = c->as_array();
      std::array<int, 4> box{};
      bool ok = arr != nullptr && arr->size() == 4;
      for (std::size_t i = 0; ok && i < 4; ++i) {
        const auto v = (*arr)[i].value<std::int64_t>();
        ok = v.has_value() && *v >= 0 && *v < (1 << 20);
        if (ok) box[i] = static_cast<int>(*v);
      }
      if (!ok || box[2] == 0 || box[3] == 0)
        return fail(Errc::bad_input, where(*c) + ": object '" + spec.name +
                                         "': crop must be [x, y, w, h] with non-negative integers, w and h > 0");
      spec.crop = box;
    }
    for (const auto& [key, value] : *t)
      if (key != "name" && key != "image" && key != "distance_mm" && key != "crop")
        return fail(Errc::bad_input,
                    where(value) + ": object '" + spec.name + "': unknown field '" + std::string(key.str()) + "'");
    m.objects.push_back(std::move(spec));
  }
  return m;
}

#if RANGESIFT_WITH_IMGCODECS
Result<cv::Mat> load_prepared(const ObjectSpec& spec, float reference_mm, bool allow_upscale) {
  cv::Mat img = cv::imread(spec.image, cv::IMREAD_GRAYSCALE);
  if (img.empty())
    return fail(Errc::bad_input, (spec.where.empty() ? spec.image : spec.where + ": " + spec.image) +
                                     ": cannot read image (missing or not an image)");
  if (spec.crop) {
    const auto [x, y, w, h] = *spec.crop;
    if (x + w > img.cols || y + h > img.rows)
      return fail(Errc::bad_input, spec.where + ": crop [" + std::to_string(x) + ", " + std::to_string(y) + ", " +
                                       std::to_string(w) + ", " + std::to_string(h) + "] exceeds the " +
                                       std::to_string(img.cols) + "x" + std::to_string(img.rows) + " image " +
                                       spec.image);
    img = img(cv::Rect(x, y, w, h)).clone();
  }
  const double f = rescale_factor(spec.distance_mm, reference_mm, allow_upscale);
  if (f != 1.0) {
    cv::Mat scaled;
    cv::resize(img, scaled, cv::Size(), f, f, f < 1.0 ? cv::INTER_AREA : cv::INTER_LINEAR);
    img = scaled;
  }
  if (img.cols < 16 || img.rows < 16)
    return fail(Errc::bad_input, spec.image + ": " + std::to_string(img.cols) + "x" + std::to_string(img.rows) +
                                     " after crop/rescale is too small for SIFT (16x16 minimum)");
  return img;
}

Result<db::NewObject> describe_object(const ObjectSpec& spec, float reference_mm, sift::Sifter& sifter,
                                      bool allow_upscale) {
  auto img = load_prepared(spec, reference_mm, allow_upscale);
  if (!img) return std::unexpected(img.error());
  sift::Features f;
  if (auto s = sifter.process(*img, f); !s) return std::unexpected(s.error().context(spec.image));
  db::NewObject o;
  o.name = spec.name;
  o.image_path = spec.image_as_written.empty() ? spec.image : spec.image_as_written;
  o.width = img->cols;
  o.height = img->rows;
  o.distance_mm = spec.distance_mm;
  o.descriptors = std::move(f.descriptors);
  o.keypoints.reserve(f.keypoints.size());
  for (const auto& k : f.keypoints) o.keypoints.push_back({k.x, k.y, k.sigma, k.angle});
  return o;
}
#endif

}  // namespace rangesift::tools
