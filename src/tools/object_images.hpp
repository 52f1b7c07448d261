#pragma once
// Shared by `db build|add` and `match`: reading a reference or query image, cropping, rescaling it to the
// database's reference distance (similar triangles, down-scale only unless asked), and computing our SIFT with the
// database's octave mode so queries and references are described alike.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "base/error.hpp"
#include "db/builder.hpp"
#include "db/database.hpp"
#include "sift/features.hpp"
#include "sift/sifter.hpp"

namespace rangesift::tools {

struct ObjectSpec {
  std::string name;
  std::string image;  // as resolved (manifest-relative paths made absolute or cwd-relative)
  std::string image_as_written;
  float distance_mm = 0;                   // 0 = unknown: the image is used at its own scale
  std::optional<std::array<int, 4>> crop;  // x, y, w, h
  std::string where;                       // "objects.toml:12" for messages
};

struct Manifest {
  std::vector<ObjectSpec> objects;
  std::optional<float> reference_distance_mm;
  std::optional<std::string> octaves;  // "1" | "all"
};

// Parses a TOML manifest: optional top-level `reference_distance_mm`, `octaves`; `[[object]]` tables with `name`,
// `image` (relative to the manifest), optional `distance_mm` and `crop = [x, y, w, h]`.
Result<Manifest> read_manifest(const std::string& path);

Result<db::OctaveMode> parse_octaves(const std::string& text);  // "1" | "all"
sift::SiftOptions sift_options_for(db::OctaveMode mode, const db::BuildParams& params);
db::BuildParams build_params_for(db::OctaveMode mode, int first_octave);

// Scale factor that brings an image taken at `image_mm` to `reference_mm` (1 if either is 0; capped at 1 unless
// `allow_upscale`).
double rescale_factor(float image_mm, float reference_mm, bool allow_upscale = false);

#if RANGESIFT_WITH_IMGCODECS
// Loads, crops and rescales; fills `image_size` with the processed size (the keypoint coordinate frame).
Result<cv::Mat> load_prepared(const ObjectSpec& spec, float reference_mm, bool allow_upscale);
Result<db::NewObject> describe_object(const ObjectSpec& spec, float reference_mm, sift::Sifter& sifter,
                                      bool allow_upscale = false);
#endif

}  // namespace rangesift::tools
