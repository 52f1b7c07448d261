// Per-frame cost of the drivers' pixel conversions at the thesis' colour-camera size (1296x964) and at VGA:
// ours (OpenCV imgproc, what the drivers run) against libv4lconvert in the same run, plus MJPEG decoding through
// libv4lconvert to decide whether MJPEG cameras can be supported at 18 fps on this class of machine.
// Reports p50 / p99 / max per conversion. `--smoke`: a few iterations, for CI.
#include <libv4l-plugin.h>
#include <libv4lconvert.h>
#include <linux/videodev2.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <functional>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "base/clock.hpp"
#include "base/pool.hpp"
#include "camera/convert.hpp"

namespace {

using rangesift::monotonic_ns;
using rangesift::Nanos;

struct Summary {
  double p50_ms, p99_ms, max_ms;
};

Summary measure(int iterations, const std::function<void()>& fn) {
  fn();  // warm up (allocations inside libraries, caches)
  std::vector<Nanos> t;
  t.reserve(static_cast<std::size_t>(iterations));
  for (int i = 0; i < iterations; ++i) {
    const Nanos a = monotonic_ns();
    fn();
    t.push_back(monotonic_ns() - a);
  }
  std::sort(t.begin(), t.end());
  auto at = [&](double q) {
    return rangesift::ns_to_ms(t[static_cast<std::size_t>(q * static_cast<double>(t.size() - 1))]);
  };
  return {at(0.5), at(0.99), rangesift::ns_to_ms(t.back())};
}

void report(const char* what, int w, int h, const Summary& s, const Summary* ref) {
  std::printf("%-34s %4dx%-4d p50 %7.3f ms  p99 %7.3f ms  max %7.3f ms", what, w, h, s.p50_ms, s.p99_ms, s.max_ms);
  if (ref) std::printf("  (p50 ratio vs libv4lconvert %.2f)", s.p50_ms / ref->p50_ms);
  std::printf("\n");
}

// BT.601 limited-range YUYV of a BGR image (the encoder UVC cameras use).
std::vector<std::uint8_t> to_yuyv(const cv::Mat& bgr) {
  cv::Mat yuv;
  cv::cvtColor(bgr, yuv, cv::COLOR_BGR2YUV);  // full 4:4:4, then subsample U/V of each pair
  std::vector<std::uint8_t> out(bgr.total() * 2);
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; x += 2) {
      const auto a = yuv.at<cv::Vec3b>(y, x), b = yuv.at<cv::Vec3b>(y, x + 1);
      std::uint8_t* o = &out[static_cast<std::size_t>((y * bgr.cols + x) * 2)];
      o[0] = a[0];
      o[1] = static_cast<std::uint8_t>((a[1] + b[1]) / 2);
      o[2] = b[0];
      o[3] = static_cast<std::uint8_t>((a[2] + b[2]) / 2);
    }
  return out;
}

// libv4lconvert wants a device; this one answers QUERYCAP and nothing else (conversions need no more).
int null_ioctl(void*, int, unsigned long request, void* arg) {
  if (request == VIDIOC_QUERYCAP) {
    auto* cap = static_cast<v4l2_capability*>(arg);
    *cap = {};
    std::strcpy(reinterpret_cast<char*>(cap->driver), "bench");
    cap->capabilities = cap->device_caps = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
    return 0;
  }
  errno = EINVAL;
  return -1;
}
void* null_init(int) { return nullptr; }
void null_close(void*) {}
const libv4l_dev_ops kNullOps = {null_init, null_close, null_ioctl, nullptr, nullptr, nullptr,
                                 nullptr,   nullptr,    nullptr,    nullptr, nullptr, nullptr};

}  // namespace

int main(int argc, char** argv) {
  const bool smoke = argc > 1 && std::strcmp(argv[1], "--smoke") == 0;
  const int iterations = smoke ? 3 : 300;
  const std::string image = std::string(RANGESIFT_DATA_DIR) + "/oxford_affine/graf/img1.png";
  cv::Mat src = cv::imread(image, cv::IMREAD_COLOR);
  if (src.empty()) {
    std::fprintf(stderr, "bench_convert: cannot read %s\n", image.c_str());
    return 1;
  }
  v4lconvert_data* conv = v4lconvert_create_with_dev_ops(-1, nullptr, &kNullOps);
  if (!conv) {
    std::fprintf(stderr, "bench_convert: v4lconvert_create failed\n");
    return 1;
  }
  for (auto [w, h] : {std::pair{1296, 964}, std::pair{640, 480}}) {
    cv::Mat scene;
    cv::resize(src, scene, cv::Size(w, h), 0, 0, cv::INTER_AREA);
    rangesift::FramePool pool("bench", 1, static_cast<std::size_t>(w * h * 3));
    auto out = std::move(*rangesift::PooledBuffer::acquire(pool));
    std::vector<std::uint8_t> ref_out(static_cast<std::size_t>(w * h * 3));
    v4l2_format from{}, to{};
    from.type = to.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    from.fmt.pix.width = to.fmt.pix.width = static_cast<std::uint32_t>(w);
    from.fmt.pix.height = to.fmt.pix.height = static_cast<std::uint32_t>(h);
    to.fmt.pix.pixelformat = V4L2_PIX_FMT_BGR24;
    to.fmt.pix.bytesperline = static_cast<std::uint32_t>(w * 3);
    to.fmt.pix.sizeimage = static_cast<std::uint32_t>(w * h * 3);

    // YUYV -> BGR
    auto yuyv = to_yuyv(scene);
    rangesift::camera::WireFrame f{
        rangesift::camera::WireFormat::yuyv, reinterpret_cast<const std::byte*>(yuyv.data()), yuyv.size(), w, h, 0};
    from.fmt.pix.pixelformat = V4L2_PIX_FMT_YUYV;
    from.fmt.pix.bytesperline = static_cast<std::uint32_t>(w * 2);
    from.fmt.pix.sizeimage = static_cast<std::uint32_t>(yuyv.size());
    const auto ref_yuyv = measure(iterations, [&] {
      v4lconvert_convert(conv, &from, &to, yuyv.data(), static_cast<int>(yuyv.size()), ref_out.data(),
                         static_cast<int>(ref_out.size()));
    });
    const auto ours_yuyv =
        measure(iterations, [&] { (void)rangesift::camera::convert_frame(f, rangesift::PixelFormat::bgr8, {}, out); });
    report("YUYV->BGR libv4lconvert", w, h, ref_yuyv, nullptr);
    report("YUYV->BGR ours (OpenCV)", w, h, ours_yuyv, &ref_yuyv);

    // Bayer RG8 -> BGR (GenICam colour cameras)
    cv::Mat bayer(h, w, CV_8UC1);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const auto p = scene.at<cv::Vec3b>(y, x);
        bayer.at<std::uint8_t>(y, x) = (y % 2 == 0) ? (x % 2 == 0 ? p[2] : p[1]) : (x % 2 == 0 ? p[1] : p[0]);
      }
    rangesift::camera::WireFrame fb{rangesift::camera::WireFormat::bayer_rg8,
                                    reinterpret_cast<const std::byte*>(bayer.data),
                                    bayer.total(),
                                    w,
                                    h,
                                    0};
    from.fmt.pix.pixelformat = V4L2_PIX_FMT_SRGGB8;
    from.fmt.pix.bytesperline = static_cast<std::uint32_t>(w);
    from.fmt.pix.sizeimage = static_cast<std::uint32_t>(bayer.total());
    const auto ref_bayer = measure(iterations, [&] {
      v4lconvert_convert(conv, &from, &to, bayer.data, static_cast<int>(bayer.total()), ref_out.data(),
                         static_cast<int>(ref_out.size()));
    });
    const auto ours_bayer =
        measure(iterations, [&] { (void)rangesift::camera::convert_frame(fb, rangesift::PixelFormat::bgr8, {}, out); });
    report("BayerRG8->BGR libv4lconvert", w, h, ref_bayer, nullptr);
    report("BayerRG8->BGR ours (OpenCV)", w, h, ours_bayer, &ref_bayer);

    // MJPEG -> BGR through libv4lconvert (what MJPEG support would cost per frame)
    std::vector<std::uint8_t> jpeg;
    cv::imencode(".jpg", scene, jpeg, {cv::IMWRITE_JPEG_QUALITY, 85});
    from.fmt.pix.pixelformat = V4L2_PIX_FMT_MJPEG;
    from.fmt.pix.bytesperline = 0;
    from.fmt.pix.sizeimage = static_cast<std::uint32_t>(jpeg.size());
    int rc = 0;
    const auto mjpeg = measure(iterations, [&] {
      rc = v4lconvert_convert(conv, &from, &to, jpeg.data(), static_cast<int>(jpeg.size()), ref_out.data(),
                              static_cast<int>(ref_out.size()));
    });
    if (rc != w * h * 3) {
      std::fprintf(stderr, "bench_convert: MJPEG decode failed: %s\n", v4lconvert_get_error_message(conv));
      return 1;
    }
    char what[64];
    std::snprintf(what, sizeof what, "MJPEG->BGR libv4lconvert (%zu kB)", jpeg.size() / 1024);
    report(what, w, h, mjpeg, nullptr);
    std::printf("  MJPEG decode p99 = %.0f %% of an 18 fps frame period (55.6 ms) on one core\n",
                mjpeg.p99_ms / 55.6 * 100);
  }
  v4lconvert_destroy(conv);
  return 0;
}
