// `rangesift match --db objects.rsdb IMAGE`: recognise the object in a whole image (no range data) - the quickest
// check of a database, and what the tests and benchmarks of the search stage drive.
#include <chrono>
#include <cstdio>
#include <string>

#include "base/clock.hpp"
#include "db/database.hpp"
#include "search/searcher.hpp"
#include "tools/commands.hpp"
#include "tools/object_images.hpp"

namespace rangesift::tools {
namespace {

[[maybe_unused]] std::string json_escape(std::string_view s) {  // unused without image reading
  std::string out;
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += c;
    }
  }
  return out;
}

}  // namespace

void register_match(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("match", "recognise the object in an image against a database");
  struct Opts {
    std::string db, image, octaves;
    float cutoff = search::SearchOptions{}.cutoff;
    float ratio = 0;
    std::uint32_t min_votes = search::SearchOptions{}.min_votes;
    float min_margin = search::SearchOptions{}.min_margin;
    bool verify = false;
    std::uint32_t min_inliers = search::SearchOptions{}.min_inliers;
    float distance = 0;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--db", o->db, "object database (.rsdb)")->required();
  cmd->add_option("image", o->image, "image file")->required();
  cmd->add_option("--octaves", o->octaves, "1 or all (default: the database's octave mode)");
  cmd->add_option("--cutoff", o->cutoff, "L2 distance cutoff on the 0..255 scale")->capture_default_str();
  cmd->add_option("--ratio", o->ratio, "Lowe ratio test, 0 = off")->capture_default_str();
  cmd->add_option("--min-votes", o->min_votes, "votes needed to name an object")->capture_default_str();
  cmd->add_option("--min-margin", o->min_margin, "best/runner-up votes needed")->capture_default_str();
  cmd->add_flag("--verify", o->verify, "RANSAC homography verification of the winner");
  cmd->add_option("--min-inliers", o->min_inliers, "inliers needed with --verify")->capture_default_str();
  cmd->add_option("--distance-mm", o->distance, "distance the image was taken at (rescaled to the reference)");
  cmd->add_flag("--json", o->json, "print one JSON object");
  cmd->callback([o, &exit_code] {
    auto bad = [&exit_code](const Error& e) {
      std::fprintf(stderr, "rangesift match: %s\n", e.message().c_str());
      exit_code = 1;
    };
#if RANGESIFT_WITH_IMGCODECS
    auto db = db::Database::open(o->db);
    if (!db) return bad(db.error());
    db::OctaveMode mode = db->octave_mode();
    if (!o->octaves.empty()) {
      auto m = parse_octaves(o->octaves);
      if (!m) return bad(m.error().context("--octaves"));
      mode = *m;
    }
    search::SearchOptions so;
    so.cutoff = o->cutoff;
    so.ratio = o->ratio;
    so.min_votes = o->min_votes;
    so.min_margin = o->min_margin;
    so.verify_geometry = o->verify;
    so.min_inliers = o->min_inliers;
    if (auto s = search::validate(so); !s) return bad(s.error());
    ObjectSpec spec;
    spec.image = o->image;
    spec.distance_mm = o->distance;
    auto img = load_prepared(spec, db->reference_distance_mm(), false);
    if (!img) return bad(img.error());
    sift::Sifter sifter(sift_options_for(mode, db->build_params()));
    sift::Features f;
    const Nanos t0 = monotonic_ns();
    if (auto s = sifter.process(*img, f); !s) return bad(s.error().context(o->image));
    const Nanos t1 = monotonic_ns();
    search::Searcher searcher(*db, so);
    const Nanos t2 = monotonic_ns();
    auto r = searcher.process(f);
    const Nanos t3 = monotonic_ns();
    if (!r) return bad(r.error());
    const std::string name(db->object_name(r->object_id));
    const std::string runner(db->object_name(r->runner_up_id));
    const double sift_ms = double(t1 - t0) / 1e6, search_ms = double(t3 - t2) / 1e6;
    if (o->json) {
      std::printf(
          "{\"image\":\"%s\",\"db\":\"%s\",\"object\":%s,\"object_id\":%d,\"votes\":%u,\"runner_up\":%s,"
          "\"runner_up_id\":%d,\"runner_up_votes\":%u,\"descriptors\":%u,\"inliers\":%u,\"confidence\":%.3f,"
          "\"cutoff\":%.1f,\"octaves\":\"%s\",\"kernel\":\"%s\",\"sift_ms\":%.2f,\"search_ms\":%.2f}\n",
          json_escape(o->image).c_str(), json_escape(o->db).c_str(),
          r->object_id < 0 ? "null" : ("\"" + json_escape(name) + "\"").c_str(), r->object_id, r->votes,
          r->runner_up_id < 0 ? "null" : ("\"" + json_escape(runner) + "\"").c_str(), r->runner_up_id,
          r->runner_up_votes, r->descriptors, r->inliers, static_cast<double>(r->confidence),
          static_cast<double>(so.cutoff), mode == db::OctaveMode::single ? "1" : "all",
          std::string(searcher.index().name()).c_str(), sift_ms, search_ms);
    } else {
      if (r->object_id >= 0)
        std::printf("%s: %s (id %d), %u votes", o->image.c_str(), name.c_str(), r->object_id, r->votes);
      else
        std::printf("%s: no object (best candidate %s with %u votes)", o->image.c_str(),
                    r->candidate_id >= 0 ? std::string(db->object_name(r->candidate_id)).c_str() : "-", r->votes);
      std::printf(", runner-up %s %u votes, %u descriptors", runner.empty() ? "-" : runner.c_str(), r->runner_up_votes,
                  r->descriptors);
      if (so.verify_geometry) std::printf(", %u inliers", r->inliers);
      std::printf(", confidence %.2f (SIFT %.1f ms, search %.1f ms)\n", static_cast<double>(r->confidence), sift_ms,
                  search_ms);
    }
    exit_code = 0;
#else
    bad(Error(Errc::unsupported, "this build has no image reading (RANGESIFT_WITH_IMGCODECS=OFF)"));
#endif
  });
}

}  // namespace rangesift::tools
