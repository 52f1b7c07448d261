#include "aravis/aravis_camera.hpp"

#include <arv.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <optional>
#include <utility>

#include "base/log.hpp"
#include "camera/timeouts.hpp"
#include "camera/timestamp_mapper.hpp"

namespace rangesift::camera::aravis {
namespace {

// Owns one GError and turns it into our Error.
struct GErrorHolder {
  GError* error = nullptr;
  GErrorHolder() = default;
  GErrorHolder(const GErrorHolder&) = delete;
  GErrorHolder& operator=(const GErrorHolder&) = delete;
  ~GErrorHolder() { g_clear_error(&error); }
  GError** out() {
    g_clear_error(&error);
    return &error;
  }
  explicit operator bool() const { return error != nullptr; }
  std::string message() const { return error ? std::string(error->message) : std::string(); }
};

template <class T>
void unref(T*& object) {
  if (object) g_object_unref(object);
  object = nullptr;
}

std::optional<WireFormat> wire_format_of(ArvPixelFormat f) {
  switch (f) {
    case ARV_PIXEL_FORMAT_MONO_8:
      return WireFormat::grey8;
    case ARV_PIXEL_FORMAT_RGB_8_PACKED:
      return WireFormat::rgb8;
    case ARV_PIXEL_FORMAT_BGR_8_PACKED:
      return WireFormat::bgr8;
    case ARV_PIXEL_FORMAT_BAYER_RG_8:
      return WireFormat::bayer_rg8;
    case ARV_PIXEL_FORMAT_BAYER_BG_8:
      return WireFormat::bayer_bg8;
    case ARV_PIXEL_FORMAT_BAYER_GB_8:
      return WireFormat::bayer_gb8;
    case ARV_PIXEL_FORMAT_BAYER_GR_8:
      return WireFormat::bayer_gr8;
    case ARV_PIXEL_FORMAT_YUV_422_YUYV_PACKED:
      return WireFormat::yuyv;
    case ARV_PIXEL_FORMAT_YUV_422_PACKED:
      return WireFormat::uyvy;
    case ARV_PIXEL_FORMAT_MONO_16:
    case ARV_PIXEL_FORMAT_COORD3D_C_16:
      return WireFormat::u16;
    default:
      return std::nullopt;
  }
}

// The GenICam PixelFormat names we ask for, best first, per pipeline format.
std::vector<std::string_view> preferred_formats(PixelFormat f) {
  switch (f) {
    case PixelFormat::bgr8:
    case PixelFormat::rgb8:
      return {"BGR8",         "RGB8", "BayerRG8", "BayerBG8", "BayerGB8", "BayerGR8", "YUV422_YUYV_Packed",
              "YUV422Packed", "Mono8"};
    case PixelFormat::grey8:
      return {"Mono8", "BayerRG8", "BayerBG8", "BayerGB8", "BayerGR8", "RGB8", "BGR8"};
    case PixelFormat::range_u16:
    case PixelFormat::range_f32:
      return {"Coord3D_C16", "Mono16"};
  }
  return {};
}

void on_control_lost(ArvDevice* /*device*/, gpointer flag) {
  static_cast<std::atomic<bool>*>(flag)->store(true, std::memory_order_release);
}

double param_or(const CameraConfig& c, const char* key, double fallback) {
  auto it = c.params.find(key);
  return it == c.params.end() ? fallback : it->second;
}

std::string option_or(const CameraConfig& c, const char* key, std::string fallback) {
  auto it = c.options.find(key);
  return it == c.options.end() ? std::move(fallback) : it->second;
}

// GigE Vision block ids are 16 bit and skip 0; extend them to a 64-bit per-camera frame counter.
std::uint64_t extend_frame_id(std::uint64_t raw, std::uint64_t last_raw, std::uint64_t last_extended, bool first) {
  if (first) return raw;
  if (raw > last_raw) return last_extended + (raw - last_raw);
  if (last_raw <= 0xffff) return last_extended + (raw + 0xffff - last_raw);  // wrapped (0 is never sent)
  return last_extended + 1;                                                  // device counter reset
}

// Sets a numeric GenICam feature by name, whatever its node type.
Status set_feature(ArvDevice* device, const std::string& feature, double value, const std::string& where) {
  ArvGcNode* node = arv_device_get_feature(device, feature.c_str());
  if (!node) return fail(Errc::not_found, where + ": no such parameter or GenICam feature '" + feature + "'");
  GErrorHolder err;
  if (ARV_IS_GC_FLOAT(node))
    arv_device_set_float_feature_value(device, feature.c_str(), value, err.out());
  else if (ARV_IS_GC_INTEGER(node))
    arv_device_set_integer_feature_value(device, feature.c_str(), std::llround(value), err.out());
  else if (ARV_IS_GC_BOOLEAN(node))
    arv_device_set_boolean_feature_value(device, feature.c_str(), value != 0, err.out());
  else
    return fail(Errc::unsupported, where + ": GenICam feature '" + feature + "' is not numeric");
  if (err) return fail(Errc::io, where + ": the camera refused it: " + err.message());
  return {};
}

}  // namespace

struct AravisCamera::Impl {
  ArvCamera* camera = nullptr;
  ArvStream* stream = nullptr;
  gulong control_lost_handler = 0;
  std::atomic<bool> control_lost{false};
  std::mutex device_mutex;  // camera/stream pointers vs. set_parameter() from the control thread

  Settings settings;
  bool configured = false;
  bool streaming = false;
  std::optional<WireFormat> wire;
  RangeScale scale;
  Nanos timeout_ns = 0;
  std::function<void(_ArvCamera*)> on_open;

  TimestampMapper clock;
  bool have_frame_id = false;
  std::uint64_t last_raw_id = 0;
  std::uint64_t last_frame_id = 0;

  Stats stats;
  AravisStatistics arv_retired;  // counters of streams already destroyed (restarts)
  log::RateLimit fault_log{1'000'000'000, 3};
};

AravisCamera::AravisCamera(CameraConfig config) : config_(std::move(config)), impl_(std::make_unique<Impl>()) {
  impl_->scale.unit_mm = config_.range_unit_mm;
  impl_->scale.invalid_high = config_.range_invalid_high;
}

AravisCamera::~AravisCamera() {
  (void)stop();
  if (impl_->camera) {
    if (impl_->control_lost_handler)
      g_signal_handler_disconnect(arv_camera_get_device(impl_->camera), impl_->control_lost_handler);
    unref(impl_->camera);
  }
}

Status AravisCamera::open() {
  std::lock_guard lock(impl_->device_mutex);
  if (impl_->camera) return {};
  // Interfaces are process-wide in Aravis. A "Fake_*" id is a test camera: use only the in-process Fake interface
  // so opening it never broadcasts a GigE discovery; options.interfaces = "GigEVision,Fake" overrides.
  const std::string& dev = config_.device;
  std::string interfaces = option_or(config_, "interfaces", dev.starts_with("Fake_") ? "Fake" : "");
  if (!interfaces.empty()) {
    for (const char* known : {"GigEVision", "USB3Vision", "Fake"}) {
      if (interfaces.find(known) != std::string::npos)
        arv_enable_interface(known);
      else
        arv_disable_interface(known);
    }
  }
  GErrorHolder err;
  impl_->camera = arv_camera_new(dev.empty() ? nullptr : dev.c_str(), err.out());
  if (!impl_->camera && !dev.empty()) {
    // Not a device id, physical id or address: try it as a serial number.
    arv_update_device_list();
    for (unsigned i = 0; i < arv_get_n_devices() && !impl_->camera; ++i) {
      const char* serial = arv_get_device_serial_nbr(i);
      const char* id = arv_get_device_id(i);
      if (serial && id && dev == serial) impl_->camera = arv_camera_new(id, err.out());
    }
  }
  if (!impl_->camera) {
    return fail(Errc::not_found, "camera '" + config_.name + "': Aravis device '" + (dev.empty() ? "(first)" : dev) +
                                     "' not found: " + err.message());
  }
  impl_->control_lost.store(false);
  impl_->control_lost_handler = g_signal_connect(arv_camera_get_device(impl_->camera), "control-lost",
                                                 G_CALLBACK(on_control_lost), &impl_->control_lost);
  impl_->clock.reset();
  impl_->have_frame_id = false;
  const char* vendor = arv_camera_get_vendor_name(impl_->camera, nullptr);
  const char* model = arv_camera_get_model_name(impl_->camera, nullptr);
  const char* serial = arv_camera_get_device_serial_number(impl_->camera, nullptr);
  RS_LOG(info, "camera", "%s: opened Aravis camera %s %s (serial %s)", config_.name.c_str(), vendor ? vendor : "?",
         model ? model : "?", serial ? serial : "?");
  if (impl_->on_open) impl_->on_open(impl_->camera);
  return {};
}

Status AravisCamera::configure(const Settings& settings) {
  std::lock_guard lock(impl_->device_mutex);
  if (!impl_->camera) return fail(Errc::invalid_argument, "camera '" + config_.name + "': configure() before open()");
  ArvCamera* cam = impl_->camera;
  GErrorHolder err;
  const std::string where = "camera '" + config_.name + "': ";

  // Pixel format: the configured GenICam name, or the best one the camera offers for the pipeline format.
  std::string format = option_or(config_, "pixel_format", "");
  if (format.empty()) {
    guint n = 0;
    const char** available = arv_camera_dup_available_pixel_formats_as_strings(cam, &n, err.out());
    for (std::string_view want : preferred_formats(settings.format)) {
      for (guint i = 0; i < n && format.empty(); ++i)
        if (available[i] && want == available[i]) format = want;
      if (!format.empty()) break;
    }
    g_free(static_cast<void*>(available));
    if (format.empty())
      return fail(Errc::unsupported,
                  where + "offers no pixel format that converts to " + std::string(to_string(settings.format)));
  }
  arv_camera_set_pixel_format_from_string(cam, format.c_str(), err.out());
  if (err) return fail(Errc::invalid_argument, where + "pixel_format = \"" + format + "\": " + err.message());
  const auto wire = wire_format_of(arv_camera_get_pixel_format(cam, nullptr));
  if (!wire || !convertible(*wire, settings.format))
    return fail(Errc::unsupported,
                where + "pixel_format = \"" + format + "\" cannot become " + std::string(to_string(settings.format)));
  impl_->wire = wire;

  // Region of interest: width/height from the settings, offsets from params.offset_x / offset_y.
  gint x = 0, y = 0, w = 0, h = 0;
  arv_camera_get_region(cam, &x, &y, &w, &h, nullptr);
  const gint nx = static_cast<gint>(param_or(config_, "offset_x", x));
  const gint ny = static_cast<gint>(param_or(config_, "offset_y", y));
  const gint nw = settings.width > 0 ? settings.width : w;
  const gint nh = settings.height > 0 ? settings.height : h;
  if (nx != x || ny != y || nw != w || nh != h) {
    arv_camera_set_region(cam, nx, ny, nw, nh, err.out());
    if (err)
      return fail(Errc::invalid_argument, where + "region " + std::to_string(nw) + "x" + std::to_string(nh) + "+" +
                                              std::to_string(nx) + "+" + std::to_string(ny) + ": " + err.message());
  }

  if (settings.trigger == TriggerMode::free_run) {
    if (arv_camera_is_feature_available(cam, "TriggerMode", nullptr)) arv_camera_clear_triggers(cam, nullptr);
  } else {
    const std::string source =
        settings.trigger == TriggerMode::software ? "Software" : option_or(config_, "trigger_source", "Line0");
    arv_camera_set_trigger(cam, source.c_str(), err.out());
    if (err) return fail(Errc::unsupported, where + "trigger source \"" + source + "\": " + err.message());
  }
  if (settings.fps > 0) {
    arv_camera_set_frame_rate(cam, settings.fps, err.out());
    if (err)
      return fail(Errc::invalid_argument, where + "fps = " + std::to_string(settings.fps) + ": " + err.message());
  }
  if (settings.exposure_us > 0) {
    arv_camera_set_exposure_time(cam, settings.exposure_us, err.out());
    if (err)
      return fail(Errc::invalid_argument,
                  where + "exposure_us = " + std::to_string(settings.exposure_us) + ": " + err.message());
  }
  if (settings.gain_db >= 0) {
    arv_camera_set_gain(cam, settings.gain_db, err.out());
    if (err)
      return fail(Errc::invalid_argument,
                  where + "gain_db = " + std::to_string(settings.gain_db) + ": " + err.message());
  }

  // GigE Vision transport: packet size from params.packet_size, else negotiated (largest that gets through).
  if (arv_camera_is_gv_device(cam)) {
    const double packet = param_or(config_, "packet_size", 0);
    if (packet > 0 || !arv_camera_is_feature_available(cam, "GevSCPSPacketSize", nullptr)) {
      // No GevSCPSPacketSize node (simple cameras, the simulator): Aravis writes the bootstrap register.
      if (packet > 0) arv_camera_gv_set_packet_size(cam, static_cast<gint>(packet), err.out());
      if (err)
        return fail(Errc::invalid_argument, where + "packet_size = " + std::to_string(packet) + ": " + err.message());
    } else {
      arv_camera_gv_auto_packet_size(cam, err.out());
      if (err)
        RS_LOG(warning, "camera", "%s: packet size negotiation failed (%s), keeping the camera's", config_.name.c_str(),
               err.message().c_str());
    }
  }

  // Range scaling: the camera's Scan3d nodes when present, else the config's range_unit_mm.
  impl_->scale = RangeScale{config_.range_unit_mm, 0.0, config_.range_invalid_high};
  if (*wire == WireFormat::u16) {
    if (arv_camera_is_feature_available(cam, "Scan3dCoordinateScale", nullptr)) {
      const double s = arv_device_get_float_feature_value(arv_camera_get_device(cam), "Scan3dCoordinateScale", nullptr);
      if (s > 0) impl_->scale.unit_mm = s;
    }
    if (arv_camera_is_feature_available(cam, "Scan3dCoordinateOffset", nullptr))
      impl_->scale.offset_mm =
          arv_device_get_float_feature_value(arv_camera_get_device(cam), "Scan3dCoordinateOffset", nullptr);
  }

  // GenICam features by name for everything else (ToF integration time, amplitude threshold ...):
  // params."feature.<Name>" = value.
  for (const auto& [key, value] : config_.params) {
    if (!key.starts_with("feature.")) continue;
    if (auto st = set_feature(arv_camera_get_device(cam), key.substr(8), value, where + "params." + key); !st)
      return st;
  }
  impl_->settings = settings;
  impl_->configured = true;

  const double fps_now = arv_camera_is_feature_available(cam, "AcquisitionFrameRate", nullptr)
                             ? arv_camera_get_frame_rate(cam, nullptr)
                             : 0.0;
  TimeoutPolicy policy;
  policy.periods = param_or(config_, "timeout_periods", policy.periods);
  policy.floor_ns = ms_to_ns(param_or(config_, "timeout_floor_ms", 0));
  auto timeout = derive_frame_timeout(config_.name, settings, fps_now, policy);
  if (!timeout) return std::unexpected(timeout.error());
  impl_->timeout_ns = *timeout;
  RS_LOG(info, "camera", "%s: %s %dx%d -> %s, %.2f fps, timeout %.1f ms, range unit %.4g mm offset %.4g mm",
         config_.name.c_str(), format.c_str(), nw, nh, std::string(to_string(settings.format)).c_str(), fps_now,
         ns_to_ms(impl_->timeout_ns), impl_->scale.unit_mm, impl_->scale.offset_mm);
  return {};
}

Status AravisCamera::start() {
  std::lock_guard lock(impl_->device_mutex);
  if (!impl_->camera || !impl_->configured)
    return fail(Errc::invalid_argument, "camera '" + config_.name + "': start() before open() and configure()");
  if (impl_->streaming) return {};
  ArvCamera* cam = impl_->camera;
  GErrorHolder err;
  const guint payload = arv_camera_get_payload(cam, err.out());
  if (err || payload == 0)
    return fail(Errc::io, "camera '" + config_.name + "': cannot read PayloadSize: " + err.message());
  impl_->stream = arv_camera_create_stream(cam, nullptr, nullptr, err.out());
  if (!impl_->stream) return fail(Errc::io, "camera '" + config_.name + "': cannot create stream: " + err.message());
  if (ARV_IS_GV_STREAM(impl_->stream)) {
    // A fixed socket buffer from params.socket_buffer (bytes); otherwise AUTO (= payload size): a plain UDP
    // socket with the kernel default loses most of a frame that arrives in one burst.
    const double socket_buffer = param_or(config_, "socket_buffer", 0);
    if (socket_buffer > 0)
      g_object_set(impl_->stream, "socket-buffer", ARV_GV_STREAM_SOCKET_BUFFER_FIXED, "socket-buffer-size",
                   static_cast<gint>(socket_buffer), nullptr);
    else
      g_object_set(impl_->stream, "socket-buffer", ARV_GV_STREAM_SOCKET_BUFFER_AUTO, nullptr);
    const bool resend = param_or(config_, "packet_resend", 1) != 0;
    g_object_set(impl_->stream, "packet-resend",
                 resend ? ARV_GV_STREAM_PACKET_RESEND_ALWAYS : ARV_GV_STREAM_PACKET_RESEND_NEVER, nullptr);
  }
  const int n_buffers = std::max(2, static_cast<int>(param_or(config_, "buffers", 8)));
  for (int i = 0; i < n_buffers; ++i) arv_stream_push_buffer(impl_->stream, arv_buffer_new_allocate(payload));
  if (arv_camera_is_feature_available(cam, "AcquisitionMode", nullptr))
    arv_camera_set_acquisition_mode(cam, ARV_ACQUISITION_MODE_CONTINUOUS, nullptr);
  arv_camera_start_acquisition(cam, err.out());
  if (err) {
    unref(impl_->stream);
    return fail(Errc::io, "camera '" + config_.name + "': AcquisitionStart failed: " + err.message());
  }
  impl_->streaming = true;
  return {};
}

Result<PooledBuffer> AravisCamera::dequeue(FramePool& pool, Nanos timeout_ns) {
  Impl& s = *impl_;
  if (!s.streaming || !s.stream) return fail(Errc::invalid_argument, "camera '" + config_.name + "': not streaming");
  if (s.control_lost.load(std::memory_order_acquire)) {
    ++s.stats.failures;
    return fail(Errc::io, "camera '" + config_.name + "': control lost (heartbeat)");
  }
  if (timeout_ns <= 0) timeout_ns = s.timeout_ns;
  ArvBuffer* buffer =
      arv_stream_timeout_pop_buffer(s.stream, static_cast<guint64>(std::max<Nanos>(timeout_ns / 1000, 1)));
  const Nanos t_dequeue = monotonic_ns();
  if (!buffer) {
    ++s.stats.timeouts;
    return fail(Errc::timeout,
                "camera '" + config_.name + "': no frame within " + std::to_string(ns_to_ms(timeout_ns)) + " ms");
  }
  // Every path below gives the buffer back to Aravis.
  struct Requeue {
    ArvStream* stream;
    ArvBuffer* buffer;
    ~Requeue() { arv_stream_push_buffer(stream, buffer); }
  } requeue{s.stream, buffer};

  const ArvBufferStatus status = arv_buffer_get_status(buffer);
  if (status != ARV_BUFFER_STATUS_SUCCESS || arv_buffer_get_payload_type(buffer) != ARV_BUFFER_PAYLOAD_TYPE_IMAGE) {
    ++s.stats.failures;
    return fail(Errc::bad_input, "camera '" + config_.name + "': frame status " +
                                     std::to_string(static_cast<int>(status)) +
                                     (status == ARV_BUFFER_STATUS_MISSING_PACKETS ? " (missing packets)"
                                      : status == ARV_BUFFER_STATUS_TIMEOUT       ? " (frame timeout)"
                                                                                  : ""));
  }
  const auto wire = wire_format_of(arv_buffer_get_image_pixel_format(buffer));
  if (!wire) {
    ++s.stats.failures;
    return fail(Errc::unsupported, "camera '" + config_.name + "': frame pixel format 0x" +
                                       std::to_string(arv_buffer_get_image_pixel_format(buffer)) + " unknown");
  }
  auto out = PooledBuffer::acquire(pool);
  if (!out) {
    ++s.stats.underruns;
    return fail(Errc::exhausted, "camera '" + config_.name + "': pool '" + pool.name() + "' empty");
  }
  size_t size = 0;
  const void* data = arv_buffer_get_image_data(buffer, &size);
  gint pad_x = 0, pad_y = 0;
  arv_buffer_get_image_padding(buffer, &pad_x, &pad_y);
  WireFrame frame;
  frame.format = *wire;
  frame.data = static_cast<const std::byte*>(data);
  frame.bytes = size;
  frame.width = arv_buffer_get_image_width(buffer);
  frame.height = arv_buffer_get_image_height(buffer);
  frame.stride = frame.width * wire_bytes_per_pixel(*wire) + pad_x;
  if (auto st = convert_frame(frame, s.settings.format, s.scale, *out); !st) {
    ++s.stats.failures;
    return std::unexpected(st.error().context("camera '" + config_.name + "'"));
  }

  const std::uint64_t raw_id = arv_buffer_get_frame_id(buffer);
  s.last_frame_id = extend_frame_id(raw_id, s.last_raw_id, s.last_frame_id, !s.have_frame_id);
  s.last_raw_id = raw_id;
  s.have_frame_id = true;
  const auto camera_ts = static_cast<Nanos>(arv_buffer_get_timestamp(buffer));
  FrameMeta& meta = out->meta();
  meta.camera_id = static_cast<std::uint32_t>(param_or(config_, "camera_id", config_.role == Role::range ? 1 : 0));
  meta.frame_id = s.last_frame_id;
  meta.t_capture_ns = camera_ts > 0 ? s.clock.map(camera_ts, t_dequeue) : t_dequeue;
  meta.t_dequeue_ns = t_dequeue;
  meta.status = FrameStatus::ok;
  ++s.stats.completed;
  return std::move(*out);
}

Status AravisCamera::recover(RecoveryStep step) {
  switch (step) {
    case RecoveryStep::requeue: {
      // Frames that piled up while we were away are stale: hand them back so the next pop is the freshest.
      if (impl_->stream)
        while (ArvBuffer* b = arv_stream_try_pop_buffer(impl_->stream)) arv_stream_push_buffer(impl_->stream, b);
      ++impl_->stats.recoveries;
      return {};
    }
    case RecoveryStep::restart_stream: {
      ++impl_->stats.recoveries;
      if (auto st = stop(); !st) return st;
      return start();
    }
    case RecoveryStep::reopen: {
      ++impl_->stats.recoveries;
      (void)stop();
      {
        std::lock_guard lock(impl_->device_mutex);
        if (impl_->camera) {
          if (impl_->control_lost_handler)
            g_signal_handler_disconnect(arv_camera_get_device(impl_->camera), impl_->control_lost_handler);
          impl_->control_lost_handler = 0;
          unref(impl_->camera);
        }
      }
      if (auto st = open(); !st) return st;
      if (auto st = configure(impl_->settings); !st) return st;
      return start();
    }
    case RecoveryStep::usb_reset:
      break;
  }
  return fail(Errc::unsupported, "camera '" + config_.name + "': " + std::string(to_string(step)) +
                                     " is done by the USB manager (usb_id), not the Aravis driver");
}

Status AravisCamera::stop() {
  std::lock_guard lock(impl_->device_mutex);
  if (!impl_->streaming) return {};
  impl_->streaming = false;
  if (impl_->camera && !impl_->control_lost.load()) arv_camera_stop_acquisition(impl_->camera, nullptr);
  if (impl_->stream) {
    guint64 completed = 0, failures = 0, underruns = 0;
    arv_stream_get_statistics(impl_->stream, &completed, &failures, &underruns);
    impl_->arv_retired.completed += completed;
    impl_->arv_retired.failures += failures;
    impl_->arv_retired.underruns += underruns;
    unref(impl_->stream);
  }
  return {};
}

AravisStatistics AravisCamera::aravis_statistics() const {
  AravisStatistics total = impl_->arv_retired;
  if (impl_->stream) {
    guint64 completed = 0, failures = 0, underruns = 0;
    arv_stream_get_statistics(impl_->stream, &completed, &failures, &underruns);
    total.completed += completed;
    total.failures += failures;
    total.underruns += underruns;
  }
  return total;
}

Stats AravisCamera::stats() const {
  Stats s = impl_->stats;
  // Frames Aravis dropped because all its buffers were in flight never reach dequeue(): only its counter knows.
  s.underruns += aravis_statistics().underruns;
  return s;
}

namespace {

// Which camera value a runtime parameter name means: one of ArvCamera's own accessors, or a GenICam feature.
enum class Knob : std::uint8_t { exposure, gain, fps, feature };

Knob knob_of(std::string_view name) {
  if (name == "exposure_us" || name == "integration_time_us") return Knob::exposure;
  if (name == "gain_db") return Knob::gain;
  if (name == "fps") return Knob::fps;
  return Knob::feature;
}

std::string feature_of(const CameraConfig& config, std::string_view name) {
  if (name == "amplitude_threshold") return option_or(config, "amplitude_threshold_feature", "AmplitudeThreshold");
  if (name.starts_with("feature.")) return std::string(name.substr(8));
  return std::string(name);
}

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// The camera's own limits for a knob; false if it publishes none (the write is then the only check).
bool bounds_of(ArvCamera* cam, Knob knob, const std::string& feature, double& lo, double& hi) {
  GErrorHolder err;
  switch (knob) {
    case Knob::exposure:
      arv_camera_get_exposure_time_bounds(cam, &lo, &hi, err.out());
      break;
    case Knob::gain:
      arv_camera_get_gain_bounds(cam, &lo, &hi, err.out());
      break;
    case Knob::fps:
      arv_camera_get_frame_rate_bounds(cam, &lo, &hi, err.out());
      break;
    case Knob::feature: {
      ArvDevice* device = arv_camera_get_device(cam);
      ArvGcNode* node = arv_device_get_feature(device, feature.c_str());
      if (ARV_IS_GC_FLOAT(node)) {
        arv_device_get_float_feature_bounds(device, feature.c_str(), &lo, &hi, err.out());
      } else if (ARV_IS_GC_INTEGER(node)) {
        gint64 ilo = 0, ihi = 0;
        arv_device_get_integer_feature_bounds(device, feature.c_str(), &ilo, &ihi, err.out());
        lo = static_cast<double>(ilo);
        hi = static_cast<double>(ihi);
      } else {
        return false;
      }
      break;
    }
  }
  return !err && lo <= hi;
}

}  // namespace

Status AravisCamera::set_parameter(std::string_view name, double value) {
  std::lock_guard lock(impl_->device_mutex);
  const std::string where = "camera '" + config_.name + "': " + std::string(name) + " = " + number_text(value);
  if (!impl_->camera) return fail(Errc::invalid_argument, where + ": camera not open");
  ArvCamera* cam = impl_->camera;
  const Knob knob = knob_of(name);
  const std::string feature = feature_of(config_, name);
  if (knob == Knob::feature && !arv_device_get_feature(arv_camera_get_device(cam), feature.c_str()))
    return fail(Errc::not_found, where + ": no such parameter or GenICam feature '" + feature +
                                     "' (known: exposure_us, integration_time_us, gain_db, fps, amplitude_threshold, "
                                     "or a GenICam feature name)");
  // Range first: GenICam nodes do not all enforce their own Min/Max, and a clear "allowed a..b" beats a register error.
  if (double lo = 0, hi = 0; bounds_of(cam, knob, feature, lo, hi) && (value < lo || value > hi))
    return fail(Errc::invalid_argument,
                where + ": out of range (the camera allows " + number_text(lo) + " .. " + number_text(hi) + ")");
  GErrorHolder err;
  switch (knob) {
    case Knob::exposure:
      arv_camera_set_exposure_time(cam, value, err.out());
      if (!err) impl_->settings.exposure_us = value;
      break;
    case Knob::gain:
      arv_camera_set_gain(cam, value, err.out());
      if (!err) impl_->settings.gain_db = value;
      break;
    case Knob::fps:
      arv_camera_set_frame_rate(cam, value, err.out());
      if (!err) impl_->settings.fps = value;
      break;
    case Knob::feature:
      if (auto st = set_feature(arv_camera_get_device(cam), feature, value, where); !st) return st;
      break;
  }
  if (err) return fail(Errc::io, where + ": the camera refused it: " + err.message());
  RS_LOG(notice, "camera", "%s", where.c_str());
  return {};
}

Result<double> AravisCamera::get_parameter(std::string_view name) {
  std::lock_guard lock(impl_->device_mutex);
  const std::string where = "camera '" + config_.name + "': " + std::string(name);
  if (!impl_->camera) return fail(Errc::invalid_argument, where + ": camera not open");
  ArvCamera* cam = impl_->camera;
  GErrorHolder err;
  double value = 0;
  switch (knob_of(name)) {
    case Knob::exposure:
      value = arv_camera_get_exposure_time(cam, err.out());
      break;
    case Knob::gain:
      value = arv_camera_get_gain(cam, err.out());
      break;
    case Knob::fps:
      value = arv_camera_get_frame_rate(cam, err.out());
      break;
    case Knob::feature: {
      const std::string feature = feature_of(config_, name);
      ArvDevice* device = arv_camera_get_device(cam);
      ArvGcNode* node = arv_device_get_feature(device, feature.c_str());
      if (!node) return fail(Errc::not_found, where + ": no such parameter or GenICam feature '" + feature + "'");
      if (ARV_IS_GC_FLOAT(node))
        value = arv_device_get_float_feature_value(device, feature.c_str(), err.out());
      else if (ARV_IS_GC_INTEGER(node))
        value = static_cast<double>(arv_device_get_integer_feature_value(device, feature.c_str(), err.out()));
      else if (ARV_IS_GC_BOOLEAN(node))
        value = arv_device_get_boolean_feature_value(device, feature.c_str(), err.out()) ? 1 : 0;
      else
        return fail(Errc::unsupported, where + ": GenICam feature '" + feature + "' is not numeric");
      break;
    }
  }
  if (err) return fail(Errc::io, where + ": " + err.message());
  return value;
}

Nanos AravisCamera::frame_timeout_ns() const noexcept { return impl_->timeout_ns; }
WireFormat AravisCamera::wire_format() const noexcept { return impl_->wire.value_or(WireFormat::grey8); }
RangeScale AravisCamera::range_scale() const noexcept { return impl_->scale; }
bool AravisCamera::control_lost() const noexcept { return impl_->control_lost.load(); }
void AravisCamera::set_on_open(std::function<void(_ArvCamera*)> hook) { impl_->on_open = std::move(hook); }
_ArvCamera* AravisCamera::native() const noexcept { return impl_->camera; }

std::string AravisCamera::device_id() const {
  if (!impl_->camera) return config_.device;
  const char* id = arv_camera_get_device_id(impl_->camera, nullptr);
  return id ? id : config_.device;
}

Result<std::unique_ptr<Camera>> make_aravis_camera(const CameraConfig& config) {
  if (config.driver != Driver::aravis)
    return fail(Errc::invalid_argument, "camera '" + config.name + "': not an aravis camera");
  return std::make_unique<AravisCamera>(config);
}

std::vector<DeviceInfo> list_devices(bool gige, bool usb3, bool fake) {
  if (gige)
    arv_enable_interface("GigEVision");
  else
    arv_disable_interface("GigEVision");
  if (usb3)
    arv_enable_interface("USB3Vision");
  else
    arv_disable_interface("USB3Vision");
  if (fake)
    arv_enable_interface("Fake");
  else
    arv_disable_interface("Fake");
  arv_update_device_list();
  std::vector<DeviceInfo> out;
  auto str = [](const char* s) { return s ? std::string(s) : std::string(); };
  for (unsigned i = 0; i < arv_get_n_devices(); ++i) {
    out.push_back({str(arv_get_device_id(i)), str(arv_get_device_physical_id(i)), str(arv_get_device_address(i)),
                   str(arv_get_device_vendor(i)), str(arv_get_device_model(i)), str(arv_get_device_serial_nbr(i)),
                   str(arv_get_device_protocol(i))});
  }
  return out;
}

}  // namespace rangesift::camera::aravis
