// rangesift_demo_db: builds the demo object database at build time when the CLI's `db build` verb is not part of
// this build. Reads the same manifest format ([[object]] name, image, distance_mm); images are binary PPM.
// Usage: rangesift_demo_db MANIFEST OUT.rsdb REF_DISTANCE_MM OCTAVES(0 = all)
#include <toml++/toml.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <string>

#include "config/toml_guard.hpp"
#include "daemon/scene.hpp"
#include "db/builder.hpp"
#include "db/sift_params.hpp"
#include "sift/sifter.hpp"

int main(int argc, char** argv) {
  using namespace rangesift;
  if (argc != 5) {
    std::fprintf(stderr, "usage: rangesift_demo_db MANIFEST OUT.rsdb REF_DISTANCE_MM OCTAVES\n");
    return 2;
  }
  const std::string manifest = argv[1];
  const float ref = std::strtof(argv[3], nullptr);
  const int octaves = std::atoi(argv[4]);
  auto parsed = config::parse_toml_file(manifest, "manifest");
  if (!parsed) {
    std::fprintf(stderr, "%s\n", parsed.error().message().c_str());
    return 2;
  }
  const toml::table& t = *parsed;
  sift::SiftOptions so;
  so.octaves = octaves;
  sift::Sifter sifter(so);
  const db::BuildParams bp = db::build_params_of(so);
  db::DatabaseBuilder builder(octaves == 1 ? db::OctaveMode::single : db::OctaveMode::multi, ref, bp);
  const auto dir = std::filesystem::path(manifest).parent_path();
  const toml::array* objects = t["object"].as_array();
  if (objects == nullptr) {
    std::fprintf(stderr, "%s: no [[object]] tables\n", manifest.c_str());
    return 2;
  }
  for (const toml::node& n : *objects) {
    const toml::table& o = *n.as_table();
    const std::string name = o["name"].value_or(std::string());
    const std::string image = (dir / o["image"].value_or(std::string())).string();
    const double distance = o["distance_mm"].value_or(0.0);
    auto bgr = daemon::read_ppm(image);
    if (!bgr) {
      std::fprintf(stderr, "%s\n", bgr.error().message().c_str());
      return 1;
    }
    cv::Mat grey, scaled;
    cv::cvtColor(*bgr, grey, cv::COLOR_BGR2GRAY);
    // Seen from the reference distance the object is distance/ref times its stored size (similar triangles).
    const double s = distance > 0 && ref > 0 ? distance / ref : 1.0;
    if (s < 1.0) {
      cv::resize(grey, scaled, cv::Size(), s, s, cv::INTER_AREA);
    } else {
      scaled = grey;
    }
    sift::Features f;
    if (auto st = sifter.process(scaled, f); !st) {
      std::fprintf(stderr, "%s: %s\n", image.c_str(), st.error().message().c_str());
      return 1;
    }
    db::NewObject obj;
    obj.name = name;
    obj.image_path = image;
    obj.width = scaled.cols;
    obj.height = scaled.rows;
    obj.distance_mm = ref;
    obj.descriptors = f.descriptors;
    for (const auto& k : f.keypoints) obj.keypoints.push_back({k.x, k.y, k.sigma, k.angle});
    if (auto r = builder.add(std::move(obj)); !r) {
      std::fprintf(stderr, "%s: %s\n", name.c_str(), r.error().message().c_str());
      return 1;
    }
    std::printf("%s: %dx%d, %zu descriptors\n", name.c_str(), scaled.cols, scaled.rows, f.size());
  }
  if (auto st = builder.write(argv[2]); !st) {
    std::fprintf(stderr, "%s\n", st.error().message().c_str());
    return 1;
  }
  return 0;
}
