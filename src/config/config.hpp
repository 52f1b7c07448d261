#pragma once
// The daemon's configuration: one TOML file, every key validated, single keys overridable from the environment.
// This header mirrors the stages' options in plain structs so the config library depends on no stage library;
// the daemon converts them (src/daemon/stage_options.cpp).
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "base/error.hpp"
#include "camera/camera_config.hpp"

namespace rangesift::config {

enum class QueueKind : std::uint8_t { lossless, freshest };
std::string_view to_string(QueueKind k) noexcept;

// One row of the thread table: where a stage runs and what its input edge is.
struct ThreadSpec {
  std::vector<int> cpus;  // empty = any CPU
  int priority = 0;       // 0 = SCHED_OTHER, 1..99 = SCHED_FIFO
  int queue_depth = 4;    // entries of the stage's input ring
  QueueKind queue_kind = QueueKind::freshest;
  int spin_us = 0;  // consumer polls this long around each expected arrival (ipc::ArrivalAnticipator); 0 = sleep
};

struct Threads {
  ThreadSpec capture{{}, 0, 4, QueueKind::freshest};    // edge: camera -> fusion (one ring per camera)
  ThreadSpec fusion{{}, 0, 2, QueueKind::freshest};     // edge: fusion -> segment
  ThreadSpec segment{{}, 0, 16, QueueKind::lossless};   // edge: segment -> each SIFT worker
  ThreadSpec sift{{}, 0, 16, QueueKind::lossless};      // edge: each SIFT worker -> search
  ThreadSpec search{{}, 0, 64, QueueKind::lossless};    // edge: search -> broadcast
  ThreadSpec broadcast{{}, 0, 0, QueueKind::lossless};  // no output edge
  int sift_workers = 2;
};

struct DaemonSection {
  std::string status_socket = "/run/rangesift/status.sock";
  int status_period_ms = 1000;     // STATUS= update period
  int startup_timeout_ms = 10000;  // every stage must have run once by then
  bool lock_memory = false;        // mlockall
  int segment_pool = 64;           // segment job slots (images between segment and broadcast)
  int max_segment_px = 0;          // 0 = colour width*height
};

struct WatchdogSection {
  int period_ms = 0;              // 0 = WATCHDOG_USEC/2 from systemd, else 500
  int stall_ms = 1000;            // a stage heartbeat older than this is a stall
  int limit_ms = 5000;            // stalled longer than this: stop petting, systemd restarts us
  int recover_interval_ms = 500;  // capture: time between recovery steps while no frames arrive
};

struct SceneObject {
  std::string name;                      // must match the database's object name (ground truth)
  std::string image;                     // binary PPM (P6), resolved against the config file's directory
  double width_mm = 600;                 // physical width of the poster; height follows the photo's aspect
  double x = 0, y = 0;                   // direction in the colour view: fraction of the half-width/half-height, -1..1
  double near_mm = 2000, far_mm = 5000;  // the poster moves between these distances
  double period_s = 10;                  // one near->far->near cycle; 0 = stays at near_mm
  double phase = 0;                      // 0..1 of a period
};

struct SceneSection {
  double wall_mm = 7000;
  std::uint32_t seed = 1;
  std::vector<SceneObject> objects;
};

struct FusionSection {
  double max_gap_ms = 25;
};

struct SegmentSection {
  int bins = 9;
  double min_range_mm = 0;
  double max_range_mm = 8000;
  double ignore_beyond_mm = 0;  // 0 = keep everything up to max_range_mm
  double max_area_fraction = 0.5;
  int min_area_px = 20;  // in range-image pixels
  int morph_open = 1;
  int morph_close = 1;
  double merge_gap_mm = 150;  // the segment library's default
};

// Where a range pixel lands in the colour image (the segment library's Calibration, mirrored). No [calibration]
// section = colocated: both cameras share position and optical axis (synthetic sources: the generator's own focal
// lengths; real cameras: the same field of view, i.e. scaling by the image-size ratio).
enum class CalibrationMode : std::uint8_t { colocated, linear, pinhole };
std::string_view to_string(CalibrationMode m) noexcept;

struct IntrinsicsSection {
  double fx = 0, fy = 0, cx = 0, cy = 0;  // pixels; focal lengths > 0
  int width = 0, height = 0;              // the image these belong to; must match the camera's size
};

struct CalibrationSection {
  CalibrationMode mode = CalibrationMode::colocated;
  // linear (thesis 8.2.1): colour = scale * range + offset per axis, pixel-edge coordinates.
  double scale_x = 1, scale_y = 1, offset_x = 0, offset_y = 0;
  // pinhole: p_colour = R * p_range + t (millimetres, x right, y down, z forward).
  IntrinsicsSection range, colour;
  std::array<double, 9> rotation{1, 0, 0, 0, 1, 0, 0, 0, 1};  // row-major
  std::array<double, 3> translation_mm{0, 0, 0};
  bool radial = false;  // range values are distances along the ray (ToF), not z
};

struct RescaleSection {
  bool enabled = true;
  double reference_distance_mm = 0;  // 0 = the database's reference distance
  bool allow_upscale = false;
  int min_side_px = 16;
};

struct SiftSection {
  int first_octave = -1;
  int octaves = 0;  // 0 = all
  int intervals = 3;
  double sigma = 1.6;
  double contrast_threshold = 0.04;
  double edge_threshold = 10;
  int max_keypoints = 0;
};

struct SearchSection {
  std::string database;  // resolved against the config file's directory
  int cutoff = 100;
  int min_votes = 3;
  double min_margin = 1.2;
  double ratio = 0;
  bool verify_geometry = false;
  int min_inliers = 6;
};

enum class OutputMode : std::uint8_t { broadcast, multicast, unicast };
std::string_view to_string(OutputMode m) noexcept;

struct OutputSection {
  OutputMode mode = OutputMode::broadcast;
  std::string address = "255.255.255.255";
  int port = 47800;
  std::string interface;  // empty = kernel's choice
  int ttl = 1;
  bool loopback = true;  // multicast: deliver to listeners on this host too
};

// Optional DDS output beside UDP (src/dds, docs/dds.md). Discovery and data are confined to `interfaces`.
struct DdsSection {
  bool enabled = false;
  int domain_id = 0;                    // 0..232 (DDS port mapping limit)
  std::vector<std::string> interfaces;  // Cyclone network interface names or addresses; empty = Cyclone's choice
  std::string topic = "rt/rangesift/detections";  // ROS 2 topic /rangesift/detections
  std::string xml;  // raw Cyclone XML configuration; replaces the one built from `interfaces`
};

// Where SIFT + search run (docs/dds.md "Off-loading"): on board only; SIFT + search on remote workers (`rangesift
// worker`) over DDS with [dds]'s domain and interfaces ("remote"); or SIFT on board and the search on remote searchers
// holding the database, descriptors over DDS ("remote-search"). Remote modes fall back to the board when no worker is
// live or one misses the deadline. A `rangesift worker` serves the role its own file's mode names: "remote-search" =
// searcher (descriptors in), anything else = SIFT + search (segments in).
enum class OffloadMode : std::uint8_t { local, remote, remote_search };
struct OffloadSection {
  OffloadMode mode = OffloadMode::local;
  int deadline_ms = 500;  // a segment unanswered this long is re-sent to another worker or processed on board
  int max_in_flight = 2;  // per worker: segments sent and not yet answered; beyond it segments stay on board
};

struct Config {
  std::string file;  // as given
  std::string dir;   // directory relative paths are resolved against
  DaemonSection daemon;
  WatchdogSection watchdog;
  std::vector<camera::CameraConfig> cameras;
  SceneSection scene;
  FusionSection fusion;
  SegmentSection segment;
  CalibrationSection calibration;
  RescaleSection rescale;
  SiftSection sift;
  SearchSection search;
  OutputSection output;
  DdsSection dds;
  OffloadSection offload;
  Threads threads;
};

// The parameters SIGHUP may change without a restart.
struct RuntimeParams {
  int bins = 9;
  double reference_distance_mm = 0;
  int octaves = 0;
  int cutoff = 100;
  int min_votes = 3;
  friend bool operator==(const RuntimeParams&, const RuntimeParams&) = default;
};
RuntimeParams runtime_params(const Config& c) noexcept;

// Environment overrides: RANGESIFT__<TABLE>__<KEY>=<toml value>, e.g. RANGESIFT__SEGMENT__BINS=12,
// RANGESIFT__THREADS__SIFT__PRIORITY=20, RANGESIFT__CAMERA__0__FPS=15 (array index),
// RANGESIFT__SEARCH__DATABASE=x.rsdb.
inline constexpr std::string_view kEnvPrefix = "RANGESIFT__";

// Reads and validates `path`, applying environment overrides from `env` (nullptr = none; normally `environ`).
// Every problem found is reported, one per line, in the Error's message.
Result<Config> load_file(const std::string& path, char** env);
// Same from text; `name` is the file name used in messages and `dir` resolves relative paths.
Result<Config> load_text(std::string_view text, const std::string& name, const std::string& dir, char** env);

}  // namespace rangesift::config
