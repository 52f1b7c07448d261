// bench_thesis: the thesis' chapter 9-10 experiment on our stages. Six posters (real photographs) at 2/3/4/5 m in
// front of a wall at 7 m, rendered by the daemon's synthetic source (1296x964 colour, 176x144 range); an object
// database per distance in multi- and single-octave (built by `rangesift db build`, as a user would); every query
// distance x database distance x query {mo,so} x database {mo,so} x method {original, segmented, rescaled}: Sifter fps
// and quality. Then the same on real images (Oxford boat and bark zoom sequences). Writes CSV, markdown tables and
// gnuplot PNGs like figures 10.1-10.5.
//   bench_thesis --out DIR [--frames N] [--smoke]
#include <sys/stat.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "base/clock.hpp"
#include "bench/thesis/quality.hpp"
#include "bench/thesis/workload.hpp"
#include "db/database.hpp"
#include "segment/rescaler.hpp"
#include "segment/segmenter.hpp"
#include "sift/sifter.hpp"

using namespace rangesift;
using namespace rangesift::bench::thesis;

namespace {

enum Method { kOriginal, kSegmented, kRescaled, kMethods };
const char* kMethodName[] = {"original", "segmented", "rescaled"};
const char* kModeName[] = {"mo", "so"};

sift::SiftOptions sift_options(int mode) {
  sift::SiftOptions o;  // the product's defaults: first octave -1 (x2 up-sampled, as Hess and OpenCV)
  o.octaves = mode == 0 ? 0 : 1;
  return o;
}

Nanos cpu_now() { return thread_cpu_ns(); }

struct Timed {
  Nanos wall = 0, cpu = 0;
};

// Runs the Sifter on `image` (a continuous copy is made outside the timing), appends to `out`.
Timed sift_into(sift::Sifter& s, const cv::Mat& image, sift::Features& out) {
  const cv::Mat img = image.isContinuous() ? image : image.clone();
  const Nanos w0 = monotonic_ns(), c0 = cpu_now();
  if (auto st = s.process(img, out); !st) throw std::runtime_error("sift: " + st.error().message());
  return {monotonic_ns() - w0, cpu_now() - c0};
}

struct ManifestObject {
  std::string name, image;
  int distance_mm = 0;  // 0 = not given
};

// The databases are built the way a user builds them: a TOML manifest and `rangesift db build` (the product's CLI),
// then opened through Database::open like the daemon does. Fails loudly with the CLI's output.
db::Database build_with_cli(const std::string& cli, const std::string& stem, const std::vector<ManifestObject>& objects,
                            int mode, int ref_distance_mm) {
  {
    std::ofstream m(stem + ".toml");
    for (const auto& o : objects) {
      m << "[[object]]\nname = \"" << o.name << "\"\nimage = \"" << o.image << "\"\n";
      if (o.distance_mm > 0) m << "distance_mm = " << o.distance_mm << "\n";
    }
    if (!m) throw std::runtime_error("cannot write " + stem + ".toml");
  }
  std::string cmd = "'" + cli + "' db build --manifest '" + stem + ".toml' --out '" + stem + ".rsdb' --octaves " +
                    (mode == 0 ? "all" : "1");
  if (ref_distance_mm > 0) cmd += " --ref-distance " + std::to_string(ref_distance_mm);
  const std::string log = stem + ".log";
  if (std::system((cmd + " > '" + log + "' 2>&1").c_str()) != 0) {
    std::ifstream l(log);
    std::stringstream text;
    text << l.rdbuf();
    throw std::runtime_error(cmd + " failed:\n" + text.str());
  }
  auto opened = db::Database::open(stem + ".rsdb");
  if (!opened) throw std::runtime_error(opened.error().message());
  return std::move(*opened);
}

std::int32_t object_id(const db::Database& d, const std::string& name) {
  for (std::size_t i = 0; i < d.object_count(); ++i)
    if (d.object(i).name == name) return static_cast<std::int32_t>(d.object(i).id);
  throw std::runtime_error(d.path() + ": no object '" + name + "'");
}

struct Cell {
  double frames = 0;
  Nanos sift_wall = 0, sift_cpu = 0;
  std::uint64_t descriptors = 0;
  std::uint64_t right[kCutoffCount] = {};
  std::uint64_t segments = 0;  // segments showing the poster (recognition denominator)
  std::uint64_t recognised[kCutoffCount] = {};
  [[nodiscard]] double quality(int c) const { return descriptors ? 100.0 * right[c] / descriptors : 0; }
  [[nodiscard]] double accuracy(int c) const { return segments ? 100.0 * recognised[c] / segments : 0; }
  [[nodiscard]] double fps() const { return sift_wall ? frames * 1e9 / static_cast<double>(sift_wall) : 0; }
  [[nodiscard]] double fps_cpu() const { return sift_cpu ? frames * 1e9 / static_cast<double>(sift_cpu) : 0; }
};

struct Key {
  int q, d, qm, dm, method;
  auto operator<=>(const Key&) const = default;
};

std::string load_average() {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  f >> a >> b >> c;
  return a + " " + b + " " + c;
}

std::string f1(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}

std::string f2(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}

const char* kPlots = R"(set terminal pngcairo size 1200,420 noenhanced font ',9'
set style data histograms
set style histogram clustered gap 1
set style fill solid 0.8 border -1
set grid ytics
set key top right
do for [fig in "10_1 10_2 10_3 10_5"] {
  set output 'fig'.fig.'.png'
  set multiplot layout 1,3 title (fig eq "10_1" ? "Figure 10.1: Sifter fps (from Sifter CPU time), database at 4 m" : \
      fig eq "10_2" ? "Figure 10.2: Sifter fps (from Sifter CPU time), database at 2 m" : \
      fig eq "10_3" ? "Figure 10.3: quality (% descriptors right and under cutoff 100), database at 4 m" : \
      "Figure 10.5: quality (% descriptors right and under cutoff 100), database at 2 m")
  do for [q in "2 3 4"] {
    set title 'query at '.q.' m'
    set ylabel (fig eq "10_1" || fig eq "10_2") ? 'frames per second' : '% of query descriptors'
    set yrange [0:*]
    plot 'fig'.fig.'_q'.q.'.dat' using 2:xtic(1) title 'original', '' using 3 title 'segmented', '' using 4 title 'rescaled'
  }
  unset multiplot
}
set terminal pngcairo size 900,420 noenhanced font ',9'
set output 'fig_oxford.png'
set style data linespoints
set title 'Oxford zoom sequences: quality at cutoff 100 (db = img1, mo database)'
set xlabel 'image (zoom grows 2..6)'
set ylabel '% of query descriptors'
plot 'oxford.dat' using 1:2 title 'boat mo original', '' using 1:3 title 'boat so original', '' using 1:4 title 'boat so rescaled', \
     '' using 1:5 title 'bark mo original', '' using 1:6 title 'bark so original', '' using 1:7 title 'bark so rescaled'
)";

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Reproduces the thesis' chapter 10 experiment (range-enhanced SIFT speed and quality)"};
  std::string out_dir = ".";
  std::string data_dir = "../shared/data";
  std::string demo_dir = RANGESIFT_SOURCE_DIR "/config/demo";
  std::string cli = RANGESIFT_CLI;
  int frames = 2;
  bool smoke = false;
  bool no_oxford = false;
  app.add_option("--out", out_dir, "directory for databases, CSV, markdown and PNGs (created)");
  app.add_option("--cli", cli, "the rangesift CLI that builds the databases")->capture_default_str();
  app.add_option("--data", data_dir, "the shared data directory (oxford_affine)");
  app.add_option("--posters", demo_dir, "directory with the six poster photographs (binary PPM)");
  app.add_option("--frames", frames, "query frames per recording (the thesis: 10)")->check(CLI::Range(1, 100));
  app.add_flag("--smoke", smoke, "CI: 2 objects, distances 2 and 4 m, 1 frame, no Oxford");
  app.add_flag("--no-oxford", no_oxford, "skip the real-image (Oxford) part");
  CLI11_PARSE(app, argc, argv);
  if (const char* env = std::getenv("RANGESIFT_DATA_DIR")) data_dir = env;

  std::vector<Poster> posters;
  for (const char* n : {"graf", "boat", "bark", "leuven", "ubc", "ace"})
    posters.push_back({n, demo_dir + "/" + n + ".ppm"});
  std::vector<int> distances = {2000, 3000, 4000, 5000};
  if (smoke) {
    posters.resize(2);
    distances = {2000, 4000};
    frames = 1;
    no_oxford = true;
  }
  ::mkdir(out_dir.c_str(), 0755);
  ::mkdir((out_dir + "/db").c_str(), 0755);
  const std::string load_before = load_average();
  try {
    const Workload work(posters, {});
    sift::Sifter sifter[2] = {sift::Sifter(sift_options(0)), sift::Sifter(sift_options(1))};

    // Databases: one frame per poster at each distance, the poster cropped by its true box (the thesis cropped by
    // hand), saved as a photograph taken at that distance and built with `rangesift db build`.
    std::map<std::pair<int, int>, db::Database> dbs;
    std::vector<std::int32_t> ids(posters.size());
    std::fprintf(stderr, "building %zu databases with %s db build\n", distances.size() * 2, cli.c_str());
    for (int d : distances) {
      std::vector<ManifestObject> objects;
      for (std::size_t o = 0; o < posters.size(); ++o) {
        const Frame f = work.render(o, d, 0);
        const std::string image = out_dir + "/db/" + posters[o].name + "_" + std::to_string(d) + "mm.png";
        if (!cv::imwrite(image, f.colour(f.truth))) throw std::runtime_error("cannot write " + image);
        objects.push_back({posters[o].name, image, d});
      }
      for (int m = 0; m < 2; ++m) {
        const std::string stem = out_dir + "/db/db_" + std::to_string(d / 1000) + "m_" + kModeName[m];
        dbs.emplace(std::make_pair(d, m), build_with_cli(cli, stem, objects, m, d));
      }
    }
    for (std::size_t o = 0; o < posters.size(); ++o) ids[o] = object_id(dbs.begin()->second, posters[o].name);
    std::map<std::pair<int, int>, std::unique_ptr<Scorer>> scorers;
    for (auto& [k, db] : dbs) scorers[k] = std::make_unique<Scorer>(db);

    segment::SegmenterOptions seg_opts;  // the product's defaults: 9 bins over 0..8 m
    auto cal = segment::make_colocated();
    segment::Segmenter segmenter(seg_opts, *cal);
    std::map<Key, Cell> cells;
    std::uint64_t frame_id = 0;
    Nanos seg_wall = 0, rescale_wall = 0;
    std::uint64_t seg_calls = 0, rescale_calls = 0;

    auto account = [&](Cell& cell, const std::vector<sift::Features>& parts, const std::vector<bool>& shows_poster,
                       int dm, int d, std::int32_t truth) {
      for (std::size_t i = 0; i < parts.size(); ++i) {
        const QueryScore s = scorers[{d, dm}]->score(parts[i], truth);
        cell.descriptors += s.descriptors;
        for (int c = 0; c < kCutoffCount; ++c) cell.right[c] += s.right_under[c];
        if (shows_poster[i]) {
          ++cell.segments;
          for (int c = 0; c < kCutoffCount; ++c) cell.recognised[c] += s.top_object[c] == truth ? 1 : 0;
        }
      }
    };

    for (std::size_t o = 0; o < posters.size(); ++o) {
      for (int q : distances) {
        std::fprintf(stderr, "queries: %s at %d mm\n", posters[o].name.c_str(), q);
        for (int fi = 0; fi < frames; ++fi) {
          const Frame f = work.render(o, q, fi + 1);  // frame 0 went into the database
          const Nanos s0 = monotonic_ns();
          auto segs = segmenter.process(f.colour.size(), segment::RangeInput{f.range, 1.f, 0xffff}, ++frame_id, 0, 0);
          seg_wall += monotonic_ns() - s0;
          ++seg_calls;
          if (!segs) throw std::runtime_error("segment: " + segs.error().message());
          const std::vector<segment::Segment> segments(segs->begin(), segs->end());
          std::vector<bool> shows;
          for (const auto& s : segments) {
            const double inter = (s.box_colour & f.truth).area();
            shows.push_back(inter >= 0.5 * std::min(s.box_colour.area(), f.truth.area()));
          }
          for (int qm = 0; qm < 2; ++qm) {
            // original: the whole frame.
            std::vector<sift::Features> whole(1);
            const Timed t_orig = sift_into(sifter[qm], f.colour, whole[0]);
            // segmented: every segment's colour box.
            std::vector<sift::Features> parts(segments.size());
            Timed t_seg;
            for (std::size_t i = 0; i < segments.size(); ++i) {
              const Timed t = sift_into(sifter[qm], f.colour(segments[i].box_colour), parts[i]);
              t_seg.wall += t.wall;
              t_seg.cpu += t.cpu;
            }
            for (int d : distances) {
              // rescaled: every segment scaled to the database distance (up-scaling allowed, as in the thesis).
              segment::RescaleOptions ro;
              ro.reference_distance_mm = static_cast<float>(d);
              ro.allow_upscale = true;
              segment::Rescaler rescaler(ro);
              std::vector<sift::Features> scaled(segments.size());
              Timed t_res;
              for (std::size_t i = 0; i < segments.size(); ++i) {
                cv::Mat buffer;
                const Nanos r0 = monotonic_ns();
                auto r = rescaler.process(f.colour, segments[i], buffer);
                rescale_wall += monotonic_ns() - r0;
                ++rescale_calls;
                if (!r) continue;  // e.g. shrunk below min_side_px: the product drops it too
                const Timed t = sift_into(sifter[qm], r->image, scaled[i]);
                t_res.wall += t.wall;
                t_res.cpu += t.cpu;
              }
              for (int dm = 0; dm < 2; ++dm) {
                const std::int32_t truth = ids[o];
                Cell& co = cells[{q, d, qm, dm, kOriginal}];
                co.frames += 1;
                co.sift_wall += t_orig.wall;
                co.sift_cpu += t_orig.cpu;
                account(co, whole, {true}, dm, d, truth);
                Cell& cs = cells[{q, d, qm, dm, kSegmented}];
                cs.frames += 1;
                cs.sift_wall += t_seg.wall;
                cs.sift_cpu += t_seg.cpu;
                account(cs, parts, shows, dm, d, truth);
                Cell& cr = cells[{q, d, qm, dm, kRescaled}];
                cr.frames += 1;
                cr.sift_wall += t_res.wall;
                cr.sift_cpu += t_res.cpu;
                account(cr, scaled, shows, dm, d, truth);
              }
            }
          }
        }
      }
    }

    // ---- CSV of every combination.
    {
      std::ofstream csv(out_dir + "/thesis_grid.csv");
      csv << "query_m,db_m,query_mode,db_mode,method,frames,sifter_fps,sifter_fps_cpu,descriptors_per_frame,"
             "quality_c100,quality_c150,quality_c200,recognition_c100,recognition_c150,recognition_c200\n";
      for (const auto& [k, c] : cells) {
        csv << k.q / 1000 << ',' << k.d / 1000 << ',' << kModeName[k.qm] << ',' << kModeName[k.dm] << ','
            << kMethodName[k.method] << ',' << c.frames << ',' << f1(c.fps()) << ',' << f1(c.fps_cpu()) << ','
            << f1(static_cast<double>(c.descriptors) / c.frames) << ',' << f1(c.quality(0)) << ',' << f1(c.quality(1))
            << ',' << f1(c.quality(2)) << ',' << f1(c.accuracy(0)) << ',' << f1(c.accuracy(1)) << ','
            << f1(c.accuracy(2)) << '\n';
      }
    }
    // ---- Figure data + markdown: clusters mo-mo, so-mo, so-so; bars original/segmented/rescaled.
    std::ostringstream md;
    md << "## Part II — range-enhanced SIFT (thesis chapter 10)\n\n"
       << "Workload: " << posters.size() << " posters (real photographs), query distances and database distances ";
    for (int d : distances) md << d / 1000 << ' ';
    md << "m, wall at 7 m, " << frames
       << " query frames per recording, synthetic source (1296x964 colour, 176x144 range, HFOV 47.5 deg, poster 700 mm "
          "wide). Load average before: "
       << load_before << ".\n\n"
       << "Sifter fps = query frames / Sifter wall time (all segments of a frame); fps(cpu) uses the Sifter thread's "
          "CPU time, which the other users of this shared machine disturb less. Quality = % of query descriptors whose "
          "nearest database neighbour is under the cutoff and of the right object (the thesis' metric). Recognition = "
          "% of poster segments whose most-voted object (votes = descriptors under the cutoff) is right.\n\n";
    struct Cluster {
      const char* name;
      int qm, dm;
    };
    const Cluster clusters[] = {{"mo-mo", 0, 0}, {"so-mo", 1, 0}, {"so-so", 1, 1}, {"mo-so", 0, 1}};
    auto table = [&](int d, bool fps_table, int cutoff_index) {
      std::string s = "| query | cluster | original | segmented | rescaled |\n|---|---|---|---|---|\n";
      for (int q : distances) {
        for (const auto& cl : clusters) {
          s += "| " + std::to_string(q / 1000) + " m | " + cl.name;
          for (int m = 0; m < kMethods; ++m) {
            const Cell& c = cells[{q, d, cl.qm, cl.dm, m}];
            s += " | " + (fps_table ? f1(c.fps()) + " (" + f1(c.fps_cpu()) + ")"
                                    : f1(c.quality(cutoff_index)) + " / " + f1(c.accuracy(cutoff_index)));
          }
          s += " |\n";
        }
      }
      return s;
    };
    auto dat = [&](const std::string& fig, int d, bool fps_plot) {
      for (int q : {2000, 3000, 4000}) {
        if (std::find(distances.begin(), distances.end(), q) == distances.end()) continue;
        std::ofstream f(out_dir + "/fig" + fig + "_q" + std::to_string(q / 1000) + ".dat");
        f << "# cluster original segmented rescaled\n";
        for (int ci = 0; ci < 3; ++ci) {
          f << clusters[ci].name;
          for (int m = 0; m < kMethods; ++m) {
            const Cell& c = cells[{q, d, clusters[ci].qm, clusters[ci].dm, m}];
            f << ' ' << (fps_plot ? c.fps_cpu() : c.quality(0));  // cpu fps: less disturbed by other users
          }
          f << '\n';
        }
      }
    };
    const int d_far = std::find(distances.begin(), distances.end(), 4000) != distances.end() ? 4000 : distances.back();
    const int d_near = distances.front();
    dat("10_1", d_far, true);
    dat("10_2", d_near, true);
    dat("10_3", d_far, false);
    dat("10_5", d_near, false);
    md << "### Sifter fps, database at " << d_far / 1000 << " m (figure 10.1): wall fps (cpu fps)\n\n"
       << table(d_far, true, 0) << "\n### Sifter fps, database at " << d_near / 1000 << " m (figure 10.2)\n\n"
       << table(d_near, true, 0);
    for (int c = 0; c < kCutoffCount; ++c) {
      md << "\n### Quality / recognition % at cutoff " << kCutoffs[c] << ", database at " << d_far / 1000
         << " m (figure 10.3)\n\n"
         << table(d_far, false, c);
      md << "\n### Quality / recognition % at cutoff " << kCutoffs[c] << ", database at " << d_near / 1000
         << " m (figure 10.5)\n\n"
         << table(d_near, false, c);
    }
    md << "\nSegmentation: " << f1(seg_calls ? static_cast<double>(seg_wall) / 1e3 / seg_calls : 0)
       << " µs per frame; rescaling: "
       << f1(rescale_calls ? static_cast<double>(rescale_wall) / 1e3 / rescale_calls : 0)
       << " µs per segment (wall).\n";

    // ---- Real images: Oxford boat and bark (img1 = database, img2-6 = the same object farther away).
    if (!no_oxford) {
      std::fprintf(stderr, "oxford: boat and bark zoom sequences\n");
      const char* seqs[] = {"boat", "bark"};
      md << "\n### Real images: Oxford boat and bark zoom sequences\n\n"
         << "Database = img1 of boat and bark plus the other four poster photographs as distractors (mo or so). "
            "Queries img2-6 (the same planar scene, zoomed out: the object 'farther away'). `original` = the whole "
            "query image; `segmented` = the region of the query that img1 covers (img1's corners mapped by H1toN: "
            "the known-object box, as the range camera would give); `rescaled` = that region resized by 1/zoom "
            "(zoom = sqrt|det| of the 2x2 part of H1toN) back to img1's scale, i.e. up-scaled, the only direction "
            "this data offers. Cell = quality % at cutoff 100 / recognised (quality % at cutoff 150).\n\n"
         << "| sequence | image | zoom | query-db | original | segmented | rescaled | Sifter fps original | "
            "segmented | rescaled |\n"
         << "|---|---|---|---|---|---|---|---|---|---|\n";
      std::vector<db::Database> odb;
      std::vector<std::int32_t> oid;
      std::vector<ManifestObject> objects;
      for (const char* q : seqs) objects.push_back({q, data_dir + "/oxford_affine/" + q + "/img1.png", 0});
      for (const char* n : {"graf", "leuven", "ubc", "ace"}) objects.push_back({n, demo_dir + "/" + n + ".ppm", 0});
      for (int dm = 0; dm < 2; ++dm)
        odb.push_back(build_with_cli(cli, out_dir + "/db/oxford_" + kModeName[dm], objects, dm, 0));
      for (const char* q : seqs) oid.push_back(object_id(odb[0], q));
      Scorer oscorer[2] = {Scorer(odb[0]), Scorer(odb[1])};
      double plot[5][6] = {};
      for (int si = 0; si < 2; ++si) {
        const std::string dir = data_dir + "/oxford_affine/" + seqs[si];
        const cv::Mat first = cv::imread(dir + "/img1.png", cv::IMREAD_GRAYSCALE);
        for (int n = 2; n <= 6; ++n) {
          const cv::Mat img = cv::imread(dir + "/img" + std::to_string(n) + ".png", cv::IMREAD_GRAYSCALE);
          std::ifstream hf(dir + "/H1to" + std::to_string(n) + "p");
          double h[9];
          for (double& v : h) hf >> v;
          if (img.empty() || first.empty() || !hf)
            throw std::runtime_error("cannot read " + dir + " image/homography " + std::to_string(n));
          const double zoom = std::sqrt(std::abs(h[0] * h[4] - h[1] * h[3]));
          std::vector<cv::Point2f> corners = {{0.f, 0.f},
                                              {static_cast<float>(first.cols), 0.f},
                                              {static_cast<float>(first.cols), static_cast<float>(first.rows)},
                                              {0.f, static_cast<float>(first.rows)}};
          std::vector<cv::Point2f> mapped(4);
          cv::perspectiveTransform(corners, mapped, cv::Mat(3, 3, CV_64F, h));
          const cv::Rect box = cv::boundingRect(mapped) & cv::Rect(0, 0, img.cols, img.rows);
          for (int qm = 0; qm < 2; ++qm) {
            sift::Features fo, fs, fr;
            const Timed to = sift_into(sifter[qm], img, fo);
            const Timed ts = sift_into(sifter[qm], img(box), fs);
            cv::Mat up;
            cv::resize(img(box), up, cv::Size(), 1.0 / zoom, 1.0 / zoom, cv::INTER_LINEAR);
            const Timed tr = sift_into(sifter[qm], up, fr);
            for (int dm = 0; dm < 2; ++dm) {
              const std::int32_t truth = oid[static_cast<std::size_t>(si)];
              const QueryScore so = oscorer[dm].score(fo, truth);
              const QueryScore ss = oscorer[dm].score(fs, truth);
              const QueryScore sr = oscorer[dm].score(fr, truth);
              auto q = [](const QueryScore& s, int c) {
                return s.descriptors
                           ? 100.0 * static_cast<double>(s.right_under[c]) / static_cast<double>(s.descriptors)
                           : 0.0;
              };
              auto cell = [&](const QueryScore& s) {
                return f1(q(s, 0)) + " / " + (s.top_object[0] == truth ? "yes" : "no") + " (" + f1(q(s, 1)) + ")";
              };
              md << "| " << seqs[si] << " | img" << n << " | " << f2(zoom) << " | " << kModeName[qm] << '-'
                 << kModeName[dm] << " | " << cell(so) << " | " << cell(ss) << " | " << cell(sr) << " | "
                 << f1(1e9 / static_cast<double>(to.wall)) << " | " << f1(1e9 / static_cast<double>(ts.wall)) << " | "
                 << f1(1e9 / static_cast<double>(tr.wall)) << " |\n";
              if (dm == 0) {
                if (qm == 0) plot[n - 2][si * 3 + 0] = q(so, 0);
                if (qm == 1) {
                  plot[n - 2][si * 3 + 1] = q(so, 0);
                  plot[n - 2][si * 3 + 2] = q(sr, 0);
                }
              }
            }
          }
        }
      }
      std::ofstream f(out_dir + "/oxford.dat");
      for (int n = 2; n <= 6; ++n) {
        f << n;
        for (int c = 0; c < 6; ++c) f << ' ' << plot[n - 2][c];
        f << '\n';
      }
    }
    md << "\nload average after: " << load_average() << "\n";
    {
      std::ofstream m(out_dir + "/thesis_tables.md");
      m << md.str();
      std::ofstream g(out_dir + "/thesis_plots.gp");
      g << kPlots;
    }
    if (!smoke && !no_oxford) {
      if (std::system("command -v gnuplot > /dev/null 2>&1") == 0) {
        const std::string cmd = "cd '" + out_dir + "' && gnuplot thesis_plots.gp";
        if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "bench_thesis: gnuplot failed\n");
      } else {
        std::fprintf(stderr, "bench_thesis: gnuplot not installed: no PNGs\n");
      }
    }
    std::printf("%s", md.str().c_str());
    if (smoke) {
      for (const char* p : {"/thesis_grid.csv", "/thesis_tables.md", "/db/db_2m_mo.rsdb", "/fig10_1_q2.dat"}) {
        struct stat st {};
        if (::stat((out_dir + p).c_str(), &st) != 0 || st.st_size == 0) {
          std::fprintf(stderr, "bench_thesis --smoke: %s%s missing or empty\n", out_dir.c_str(), p);
          return 1;
        }
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_thesis: %s\n", e.what());
    return 1;
  }
  return 0;
}
