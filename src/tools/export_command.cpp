// `rangesift export FILE --dir DIR` and `rangesift import DIR --out FILE`: recordings to and from PNG folders.
#include <cstdio>
#include <memory>

#include "record/image_files.hpp"
#include "tools/commands.hpp"

namespace rangesift::tools {

void register_export(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("export", "write a recording's frames as PNG (colour 8-bit, range 16-bit mm)");
  struct Args {
    std::string file, dir;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("FILE", a->file, "the recording")->required();
  cmd->add_option("--dir", a->dir, "output folder (created)")->required();
  cmd->callback([a, &exit_code] {
    auto r = record::export_pngs(a->file, a->dir);
    if (!r) {
      std::fprintf(stderr, "rangesift export: %s\n", r.error().message().c_str());
      exit_code = 1;
      return;
    }
    std::printf("%llu images (%llu colour/range pairs) written to %s\n", static_cast<unsigned long long>(r->images),
                static_cast<unsigned long long>(r->pairs), a->dir.c_str());
    if (!r->damage.empty()) {
      std::fprintf(stderr, "rangesift export: recording stopped early: %s\n", r->damage.c_str());
      exit_code = 3;
      return;
    }
    exit_code = 0;
  });
}

void register_import(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("import", "make a recording from a folder of colour + 16-bit depth PNG pairs");
  struct Args {
    std::string dir, out;
    record::ImportOptions options;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("DIR", a->dir, "<name>_rgb.png + <name>_depth_mm.png pairs, or color/ + depth/")->required();
  cmd->add_option("--out", a->out, "the recording to write")->required();
  cmd->add_option("--fps", a->options.fps, "frame rate to record the pairs at")->capture_default_str();
  cmd->add_option("--depth-unit-mm", a->options.depth_unit_mm, "millimetres per depth count (TUM: 0.2)")
      ->capture_default_str();
  cmd->callback([a, &exit_code] {
    auto r = record::import_pngs(a->dir, a->out, a->options);
    if (!r) {
      std::fprintf(stderr, "rangesift import: %s\n", r.error().message().c_str());
      exit_code = 1;
      return;
    }
    std::printf("%llu pairs of %dx%d written to %s\n", static_cast<unsigned long long>(r->pairs), r->width, r->height,
                a->out.c_str());
    exit_code = 0;
  });
}

}  // namespace rangesift::tools
