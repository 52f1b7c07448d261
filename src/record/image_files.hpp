#pragma once
// Recordings to and from folders of PNG images (OpenCV imgcodecs; tools and tests only, never the daemon).
//   export: NNNNNN_rgb.png (8-bit BGR) and NNNNNN_depth_mm.png (16-bit, millimetres, 0 = no return) per pair;
//           other streams as NNNNNN_<stream>.png; info.txt with the header.
//   import: the same layout (also the converted RGB-D sets in ../shared/data: <name>_rgb.png + <name>_depth_mm.png,
//           intrinsics from <name>_info.json), or Open3D/Redwood's color/NNNNN.jpg + depth/NNNNN.png.
#include <cstdint>
#include <string>

#include "base/error.hpp"

namespace rangesift::record {

struct ExportReport {
  std::uint64_t pairs = 0;
  std::uint64_t images = 0;
  std::string damage;  // non-empty: the recording stopped early (names the last good record)
};
Result<ExportReport> export_pngs(const std::string& recording, const std::string& dir);

struct ImportOptions {
  double fps = 10.0;           // recorded timing of the imported frames
  double depth_unit_mm = 1.0;  // millimetres per count of the depth images (TUM: 0.2)
  std::string config_text;     // stored in the header
};
struct ImportReport {
  std::uint64_t pairs = 0;
  int width = 0, height = 0;
};
Result<ImportReport> import_pngs(const std::string& dir, const std::string& recording, const ImportOptions& options);

}  // namespace rangesift::record
