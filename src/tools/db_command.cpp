// `rangesift db build|add|remove|list|inspect|verify`: make and look after object databases (.rsdb).
#include <unistd.h>

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <string>

#include "db/builder.hpp"
#include "db/database.hpp"
#include "tools/commands.hpp"
#include "tools/object_images.hpp"

namespace rangesift::tools {
namespace {

int report(const Error& e) {
  std::fprintf(stderr, "rangesift db: %s\n", e.message().c_str());
  return 1;
}

// A bar on a terminal, one plain line per step otherwise (logs, CI).
class Progress {
 public:
  explicit Progress(std::size_t total) : total_(total), tty_(::isatty(STDERR_FILENO) == 1) {}
  void step(std::size_t done, const std::string& what, std::size_t descriptors) {
    if (tty_) {
      const int width = 30;
      const int fill = total_ == 0 ? width : static_cast<int>(width * done / total_);
      std::fprintf(stderr, "\r[%-*.*s] %zu/%zu %-24.24s", width, fill, "##############################", done, total_,
                   what.c_str());
      if (done == total_) std::fputc('\n', stderr);
    } else {
      std::fprintf(stderr, "db: %zu/%zu %s: %zu descriptors\n", done, total_, what.c_str(), descriptors);
    }
    std::fflush(stderr);
  }

 private:
  std::size_t total_;
  bool tty_;
};

#if RANGESIFT_WITH_IMGCODECS
Status add_objects(db::DatabaseBuilder& builder, const std::vector<ObjectSpec>& specs, bool allow_upscale) {
  sift::Sifter sifter(sift_options_for(builder.octave_mode(), builder.params()));
  Progress progress(specs.size());
  for (std::size_t i = 0; i < specs.size(); ++i) {
    auto obj = describe_object(specs[i], builder.reference_distance_mm(), sifter, allow_upscale);
    if (!obj) return std::unexpected(obj.error());
    const std::size_t n = obj->keypoints.size();
    if (auto id = builder.add(std::move(*obj)); !id)
      return std::unexpected(id.error().context(specs[i].where.empty() ? specs[i].image : specs[i].where));
    progress.step(i + 1, specs[i].name, n);
  }
  return {};
}
#endif

}  // namespace

void register_db(CLI::App& app, int& exit_code) {
  auto* db_cmd = app.add_subcommand("db", "build and inspect object databases (.rsdb)");
  db_cmd->require_subcommand(1);

  // build
  {
    auto* cmd = db_cmd->add_subcommand("build", "build a database from a TOML manifest of reference images");
    struct Opts {
      std::string manifest, out, octaves = "all";
      float ref_distance = -1;
      int first_octave = -1;
      bool allow_upscale = false;
    };
    auto opts = std::make_shared<Opts>();
    cmd->add_option("--manifest", opts->manifest, "TOML: [[object]] name, image, optional distance_mm, crop=[x,y,w,h]")
        ->required();
    cmd->add_option("--out", opts->out, "database file to write (replaced atomically)")->required();
    cmd->add_option("--octaves", opts->octaves, "1 (single octave) or all")->capture_default_str();
    cmd->add_option("--ref-distance", opts->ref_distance, "reference distance in mm (images are rescaled to it)");
    cmd->add_option("--first-octave", opts->first_octave, "SIFT first octave (-1 = up-sampled x2)")
        ->capture_default_str();
    cmd->add_flag("--allow-upscale", opts->allow_upscale, "also enlarge images taken farther than the reference");
    cmd->callback([opts, &exit_code] {
#if RANGESIFT_WITH_IMGCODECS
      auto m = read_manifest(opts->manifest);
      if (!m) return void(exit_code = report(m.error()));
      std::string oct = opts->octaves;
      if (m->octaves && oct == "all") oct = *m->octaves;
      auto mode = parse_octaves(oct);
      if (!mode) return void(exit_code = report(mode.error().context("--octaves")));
      float ref = opts->ref_distance >= 0 ? opts->ref_distance : m->reference_distance_mm.value_or(0.f);
      db::DatabaseBuilder builder(*mode, ref, build_params_for(*mode, opts->first_octave));
      if (auto s = add_objects(builder, m->objects, opts->allow_upscale); !s)
        return void(exit_code = report(s.error()));
      if (auto s = builder.write(opts->out); !s) return void(exit_code = report(s.error()));
      std::printf("%s: %zu objects, %zu descriptors, octaves %s, reference distance %.0f mm\n", opts->out.c_str(),
                  builder.object_count(), builder.descriptor_count(), oct.c_str(), static_cast<double>(ref));
      exit_code = 0;
#else
      exit_code = report(Error(Errc::unsupported, "this build has no image reading (RANGESIFT_WITH_IMGCODECS=OFF)"));
#endif
    });
  }

  // add
  {
    auto* cmd = db_cmd->add_subcommand("add", "add objects (from a manifest, or one --name/--image) to a database");
    struct Opts {
      std::string db, manifest, name, image;
      float distance = 0;
      std::vector<int> crop;
      bool allow_upscale = false;
    };
    auto opts = std::make_shared<Opts>();
    cmd->add_option("db,--db", opts->db, "database file")->required();
    cmd->add_option("--manifest", opts->manifest, "TOML manifest of objects to add");
    cmd->add_option("--name", opts->name, "object name (with --image)");
    cmd->add_option("--image", opts->image, "reference image (with --name)");
    cmd->add_option("--distance-mm", opts->distance, "distance the image was taken at");
    cmd->add_option("--crop", opts->crop, "x y w h")->expected(4);
    cmd->add_flag("--allow-upscale", opts->allow_upscale, "also enlarge images taken farther than the reference");
    cmd->callback([opts, &exit_code] {
#if RANGESIFT_WITH_IMGCODECS
      auto db = db::Database::open(opts->db);
      if (!db) return void(exit_code = report(db.error()));
      std::vector<ObjectSpec> specs;
      if (!opts->manifest.empty()) {
        auto m = read_manifest(opts->manifest);
        if (!m) return void(exit_code = report(m.error()));
        specs = std::move(m->objects);
      }
      if (!opts->name.empty() || !opts->image.empty()) {
        if (opts->name.empty() || opts->image.empty())
          return void(exit_code = report(Error(Errc::invalid_argument, "--name and --image go together")));
        ObjectSpec s;
        s.name = opts->name;
        s.image = s.image_as_written = opts->image;
        s.distance_mm = opts->distance;
        s.where = opts->image;
        if (opts->crop.size() == 4)
          s.crop = std::array<int, 4>{opts->crop[0], opts->crop[1], opts->crop[2], opts->crop[3]};
        specs.push_back(std::move(s));
      }
      if (specs.empty())
        return void(exit_code =
                        report(Error(Errc::invalid_argument, "nothing to add: give --manifest or --name/--image")));
      auto builder = db::DatabaseBuilder::from(*db);
      if (auto s = add_objects(builder, specs, opts->allow_upscale); !s) return void(exit_code = report(s.error()));
      db = db::Database{};  // unmap before replacing the file
      if (auto s = builder.write(opts->db); !s) return void(exit_code = report(s.error()));
      std::printf("%s: %zu objects, %zu descriptors\n", opts->db.c_str(), builder.object_count(),
                  builder.descriptor_count());
      exit_code = 0;
#else
      exit_code = report(Error(Errc::unsupported, "this build has no image reading (RANGESIFT_WITH_IMGCODECS=OFF)"));
#endif
    });
  }

  // remove
  {
    auto* cmd = db_cmd->add_subcommand("remove", "remove objects by name or id");
    struct Opts {
      std::string db;
      std::vector<std::string> names;
      std::vector<std::uint32_t> ids;
    };
    auto opts = std::make_shared<Opts>();
    cmd->add_option("db,--db", opts->db, "database file")->required();
    cmd->add_option("--name", opts->names, "object name (repeatable)");
    cmd->add_option("--id", opts->ids, "object id (repeatable)");
    cmd->callback([opts, &exit_code] {
      auto db = db::Database::open(opts->db);
      if (!db) return void(exit_code = report(db.error()));
      auto builder = db::DatabaseBuilder::from(*db);
      std::vector<std::uint32_t> ids = opts->ids;
      for (const auto& name : opts->names) {
        bool found = false;
        for (std::size_t i = 0; i < db->object_count(); ++i)
          if (db->object(i).name == name) {
            ids.push_back(db->object(i).id);
            found = true;
          }
        if (!found)
          return void(exit_code = report(Error(Errc::not_found, opts->db + ": no object named '" + name + "'")));
      }
      if (ids.empty()) return void(exit_code = report(Error(Errc::invalid_argument, "give --name or --id")));
      for (std::uint32_t id : ids)
        if (!builder.remove(id))
          return void(exit_code =
                          report(Error(Errc::not_found, opts->db + ": no object with id " + std::to_string(id))));
      db = db::Database{};
      if (auto s = builder.write(opts->db); !s) return void(exit_code = report(s.error()));
      std::printf("%s: removed %zu, %zu objects left\n", opts->db.c_str(), ids.size(), builder.object_count());
      exit_code = 0;
    });
  }

  // list
  {
    auto* cmd = db_cmd->add_subcommand("list", "list the objects");
    auto path = std::make_shared<std::string>();
    cmd->add_option("db,--db", *path, "database file")->required();
    cmd->callback([path, &exit_code] {
      auto db = db::Database::open(*path);
      if (!db) return void(exit_code = report(db.error()));
      std::printf("%6s  %-24s %11s %11s %8s  %s\n", "id", "name", "descriptors", "size", "dist_mm", "image");
      for (std::size_t i = 0; i < db->object_count(); ++i) {
        const auto& o = db->object(i);
        const std::string size = std::to_string(o.width) + "x" + std::to_string(o.height);
        std::printf("%6u  %-24s %11u %11s %8.0f  %s\n", o.id, o.name.c_str(), o.descriptor_count, size.c_str(),
                    static_cast<double>(o.distance_mm), o.image_path.c_str());
      }
      exit_code = 0;
    });
  }

  // inspect
  {
    auto* cmd = db_cmd->add_subcommand("inspect", "format, parameters, counts and per-object statistics");
    auto path = std::make_shared<std::string>();
    cmd->add_option("db,--db", *path, "database file")->required();
    cmd->callback([path, &exit_code] {
      auto db = db::Database::open(*path);
      if (!db) return void(exit_code = report(db.error()));
      const auto& p = db->build_params();
      const std::time_t created = static_cast<std::time_t>(db->created_unix_s());
      char when[32] = "?";
      if (std::tm tm{}; ::gmtime_r(&created, &tm) != nullptr)
        std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", &tm);
      std::printf("file:               %s (%" PRIu64 " bytes)\n", db->path().c_str(), db->file_bytes());
      std::printf("format version:     %u, descriptors SIFT-128 uint8\n", db->format_version());
      std::printf("created:            %s\n", when);
      std::printf("checksum (XXH64):   %016" PRIx64 " (verified)\n", db->checksum());
      std::printf("octave mode:        %s\n",
                  db->octave_mode() == db::OctaveMode::single ? "single (1)" : "multi (all)");
      std::printf("reference distance: %.0f mm\n", static_cast<double>(db->reference_distance_mm()));
      std::printf(
          "SIFT parameters:    first_octave %d, octaves %d, intervals %d, sigma %.2f, contrast %.3f, edge %.1f\n",
          p.first_octave, p.octaves, p.intervals, static_cast<double>(p.sigma),
          static_cast<double>(p.contrast_threshold), static_cast<double>(p.edge_threshold));
      std::printf("objects:            %zu\ndescriptors:        %zu\n\n", db->object_count(), db->descriptor_count());
      std::printf("%6s  %-24s %11s %9s %9s %9s\n", "id", "name", "descriptors", "sigma_med", "sigma_max", "mean_norm");
      for (std::size_t i = 0; i < db->object_count(); ++i) {
        const auto& o = db->object(i);
        std::vector<float> sig;
        double norm = 0;
        for (std::uint32_t k = 0; k < o.descriptor_count; ++k) {
          sig.push_back(db->keypoints()[o.first_descriptor + k].sigma);
          const std::uint8_t* d = db->descriptors() + std::size_t{o.first_descriptor + k} * 128;
          double s = 0;
          for (int j = 0; j < 128; ++j) s += double(d[j]) * d[j];
          norm += std::sqrt(s);
        }
        std::sort(sig.begin(), sig.end());
        std::printf("%6u  %-24s %11u %9.2f %9.2f %9.1f\n", o.id, o.name.c_str(), o.descriptor_count,
                    sig.empty() ? 0.0 : double(sig[sig.size() / 2]), sig.empty() ? 0.0 : double(sig.back()),
                    o.descriptor_count ? norm / o.descriptor_count : 0.0);
      }
      exit_code = 0;
    });
  }

  // verify
  {
    auto* cmd = db_cmd->add_subcommand("verify", "check structure and checksum; exit 0 only if the file is intact");
    auto path = std::make_shared<std::string>();
    cmd->add_option("db,--db", *path, "database file")->required();
    cmd->callback([path, &exit_code] {
      auto db = db::Database::open(*path);
      if (!db) return void(exit_code = report(db.error()));
      std::printf("%s: OK (checksum %016" PRIx64 ", %zu objects, %zu descriptors)\n", path->c_str(), db->checksum(),
                  db->object_count(), db->descriptor_count());
      exit_code = 0;
    });
  }
}

}  // namespace rangesift::tools
