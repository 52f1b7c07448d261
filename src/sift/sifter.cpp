#include "sift/sifter.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <string>
#include <utility>

#include "base/resident.hpp"
#include "sift/kernels.hpp"
#include "sift/keypoint_ops.hpp"
#include "sift/worker_pool.hpp"

namespace rangesift::sift {
namespace {

constexpr float kInputBlur = 0.5f;  // assumed blur of the camera image (Lowe)
constexpr int kMaxIntervals = 10;
// An octave smaller than this has no pixel left inside the detection border
// worth a keypoint.
constexpr int kMinOctaveSide = 2 * kImageBorder + 2;

std::string fmt(const char* f, auto... args) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, args...);
  return buf;
}

}  // namespace

Status validate(const SiftOptions& o) {
  if (o.first_octave < -1 || o.first_octave > 8) {
    return fail(Errc::invalid_argument, fmt("sift: first_octave %d out of range [-1, 8]", o.first_octave));
  }
  if (o.octaves < 0 || o.octaves > 32) {
    return fail(Errc::invalid_argument, fmt("sift: octaves %d out of range [0 (all), 32]", o.octaves));
  }
  if (o.intervals < 1 || o.intervals > kMaxIntervals) {
    return fail(Errc::invalid_argument, fmt("sift: intervals %d out of range [1, %d]", o.intervals, kMaxIntervals));
  }
  if (!(o.sigma >= 0.6f && o.sigma <= 8.f)) {
    return fail(Errc::invalid_argument, fmt("sift: sigma %g out of range [0.6, 8]", static_cast<double>(o.sigma)));
  }
  if (!(o.contrast_threshold >= 0.f && o.contrast_threshold <= 1.f)) {
    return fail(Errc::invalid_argument,
                fmt("sift: contrast_threshold %g out of range [0, 1]", static_cast<double>(o.contrast_threshold)));
  }
  if (!(o.edge_threshold >= 1.f && o.edge_threshold <= 1000.f)) {
    return fail(Errc::invalid_argument,
                fmt("sift: edge_threshold %g out of range [1, 1000]", static_cast<double>(o.edge_threshold)));
  }
  if (o.max_keypoints < 0) {
    return fail(Errc::invalid_argument, fmt("sift: max_keypoints %d must be >= 0 (0 = unlimited)", o.max_keypoints));
  }
  if (o.threads < 1 || o.threads > 64) {
    return fail(Errc::invalid_argument, fmt("sift: threads %d out of range [1, 64]", o.threads));
  }
  return {};
}

class Sifter::Impl {
 public:
  explicit Impl(const SiftOptions& options) { configure(options); }

  void configure(const SiftOptions& options) {
    opt_ = options;
    kernels_ = opt_.scalar_reference ? &scalar_kernels() : &simd_kernels();
    const int s = opt_.intervals;
    // Incremental blurs: image i of an octave has total blur sigma * k^i, k =
    // 2^(1/S).
    layer_kernels_.clear();
    const double k = std::pow(2.0, 1.0 / s);
    for (int i = 1; i < s + 3; ++i) {
      const double prev = std::pow(k, i - 1) * opt_.sigma;
      const double total = prev * k;
      layer_kernels_.push_back(make_gauss_kernel(std::sqrt(total * total - prev * prev)));
    }
    const float input_blur = opt_.first_octave < 0 ? 2.f * kInputBlur : kInputBlur;
    initial_kernel_ = make_gauss_kernel(std::sqrt(std::max(opt_.sigma * opt_.sigma - input_blur * input_blur, 0.01f)));
    gauss_.resize(static_cast<std::size_t>(s + 3));
    if (!pool_ || pool_->size() != opt_.threads) pool_ = std::make_unique<WorkerPool>(opt_.threads);
    desc_scratch_.resize(static_cast<std::size_t>(opt_.threads));
    dog_.resize(static_cast<std::size_t>(s + 2));
    reserve_buffers();
    footprint_ = footprint_bytes();
  }

  std::size_t reserve(const SiftCapacity& capacity) {
    capacity_ = capacity;
    reserve_buffers();
    footprint_ = footprint_bytes();
    return footprint_;
  }

  // Every buffer at the size the largest image within capacity_ needs (nothing if none was given).
  void reserve_buffers() {
    const SiftCapacity& c = capacity_;
    if (c.max_width <= 0 || c.max_height <= 0) return;
    const std::size_t frame = static_cast<std::size_t>(c.max_width) * static_cast<std::size_t>(c.max_height);
    const std::size_t px = c.max_pixels > 0 ? std::min(c.max_pixels, frame) : frame;
    const int up = opt_.first_octave < 0 ? 2 : 1;
    const std::size_t px0 = px * static_cast<std::size_t>(up * up);
    const int w0 = c.max_width * up, h0 = c.max_height * up;
    const int skip = skipped_octaves();
    // Octave o is (w0 >> o) x (h0 >> o); the octave count follows the shorter side, at most sqrt of the area.
    const int min_side = std::min({w0, h0, static_cast<int>(std::sqrt(static_cast<double>(px0)))});
    int available = 0;
    for (int m = min_side; m >= kMinOctaveSide; m /= 2) ++available;
    const int wanted = opt_.octaves > 0 ? std::min(skip + opt_.octaves, available) : available;
    // The rings blur_sweep makes, or whole images.
    const std::size_t whole = Plane::capacity_for(px0, h0);
    const bool rings = !opt_.whole_planes;
    auto ring = [&](int rows) { return rings ? Plane::ring_capacity_for(w0, rows) : whole; };
    const int s = opt_.intervals;
    // The float input: a ring unless the up-sampling reads it.
    input_.reserve(up == 2 || !rings
                       ? Plane::capacity_for(px, c.max_height)
                       : Plane::ring_capacity_for(c.max_width, image_ring_rows(initial_kernel_.radius())));
    if (up == 2) upsampled_.reserve(ring(image_ring_rows(initial_kernel_.radius())));
    // Image 0: a ring in octave 0, decimated whole into the later ones.
    gauss_[0].reserve(
        std::max(ring(image_ring_rows(layer_radius(1))), wanted > 1 ? Plane::capacity_for(px0 >> 2, h0 >> 1) : 0));
    // Layers 1..S of the octaves before the first one asked for are blurred in gauss_; those of the others straight
    // into kept_ (see octave_image()).
    if (skip > 0) {
      for (int i = 1; i <= s; ++i) gauss_[static_cast<std::size_t>(i)].reserve(whole);
    }
    // Images S+1 and S+2: rings in the last octave only (the others decimate them into the next).
    gauss_[static_cast<std::size_t>(s + 1)].reserve(wanted > 1 ? whole : ring(image_ring_rows(layer_radius(s + 2))));
    gauss_[static_cast<std::size_t>(s + 2)].reserve(wanted > 1 ? whole : ring(kSweepBand + kBlurRowGroup));
    for (int l = 0; l < s + 2; ++l) dog_[static_cast<std::size_t>(l)].reserve(ring(dog_ring_rows(radii_after(l))));
    size_kept(wanted);
    for (int o = skip; o < wanted; ++o) {
      const std::size_t need = Plane::capacity_for(px0 >> (2 * o), h0 >> o);
      for (Plane& p : kept_[static_cast<std::size_t>(o)]) p.reserve(need);
    }
    int radius = initial_kernel_.radius();
    for (const GaussKernel& k : layer_kernels_) radius = std::max(radius, k.radius());
    // Blur: kBlurRowGroup rows of w + 2 blur_pad(r) + lanes; up-sampling: one of w + 2 + lanes (lanes <= kAlign).
    scratch_.row.reserve(Plane::capacity_for(
        static_cast<std::size_t>(w0 + 2 * blur_pad(radius) + 2 + Plane::kAlign) * kBlurRowGroup, kBlurRowGroup));
    // Refined keypoints have sigma < sigma0 * 2^((S + 1.5) / S) octave pixels (layer <= S, |offset| < 1.5).
    const float max_scale =
        opt_.sigma * std::pow(2.f, (static_cast<float>(opt_.intervals) + 1.5f) / static_cast<float>(opt_.intervals));
    for (DescriptorScratch& d : desc_scratch_) sift::reserve(d, max_scale);
    const std::size_t candidates = c.max_candidates > 0 ? c.max_candidates : px / kPixelsPerCandidate;
    for (int l = 0; l < opt_.intervals; ++l)
      reserve_resident(xs_[static_cast<std::size_t>(l)], static_cast<std::size_t>(w0));
    reserve_resident(candidates_, candidates);
    reserve_resident(sorted_, candidates);
    reserve_resident(angles_, candidates);
    reserve_resident(oriented_, 2 * candidates);  // a candidate has 1.15-1.3 orientations on real images
  }

  // Octaves computed only to reach the first one asked for.
  [[nodiscard]] int skipped_octaves() const { return std::max(opt_.first_octave, 0); }

  // kept_ holds S layer planes for each octave asked for, up to octave `wanted` (storage comes with their resize).
  void size_kept(int wanted) {
    if (kept_.size() < static_cast<std::size_t>(wanted)) kept_.resize(static_cast<std::size_t>(wanted));
    const auto s = static_cast<std::size_t>(opt_.intervals);
    for (int o = skipped_octaves(); o < wanted; ++o) {
      auto& layers = kept_[static_cast<std::size_t>(o)];
      if (layers.size() < s) layers.resize(s);
    }
  }

  // Image i (0..S+2) of octave o: layers 1..S of the octaves asked for are blurred straight into kept_, so nothing
  // has to be copied out before the next octave reuses the scratch images.
  Plane& octave_image(int o, int i) {
    if (o >= skipped_octaves() && i >= 1 && i <= opt_.intervals) {
      return kept_[static_cast<std::size_t>(o)][static_cast<std::size_t>(i - 1)];
    }
    return gauss_[static_cast<std::size_t>(i)];
  }

  // Rows per step of a sweep's stages whose source is complete.
  static constexpr int kSweepBand = 8;
  // Rows a ring read by a blur of radius r must hold: the 2 r + 1 source rows of an output row, plus the rows the
  // sweep may add before the blur runs again.
  static int image_ring_rows(int consumer_radius) { return 2 * consumer_radius + 1 + kSweepBand + kBlurRowGroup; }
  // Rows a DoG ring must hold: the extremum search reads kRefineRowReach rows either side of the row it searches,
  // which trails the slowest DoG by kRefineRowReach, and the blur making this DoG runs ahead of the slowest by the
  // radii of the blurs after it (later_radii).
  static int dog_ring_rows(int later_radii) {
    return later_radii + 2 * kRefineRowReach + 1 + kSweepBand + kBlurRowGroup;
  }
  // Radius of the blur that makes image i (1..S+2) of an octave.
  [[nodiscard]] int layer_radius(int i) const { return layer_kernels_[static_cast<std::size_t>(i - 1)].radius(); }
  // The radii of the blurs making images after i + 1: how far the blur making DoG i (images i, i + 1) runs ahead of
  // the last one.
  [[nodiscard]] int radii_after(int i) const {
    int sum = 0;
    for (int j = i + 2; j <= opt_.intervals + 2; ++j) sum += layer_radius(j);
    return sum;
  }

  // Images first..S+2 of an octave (from image first - 1) as one top-to-bottom sweep: a band of image i's rows is
  // made as soon as the rows of image i - 1 within its kernel radius exist, so each blur reads rows the previous one
  // has just written (still in cache) instead of streaming whole images through memory. Same arithmetic per pixel
  // as whole-image blurs. first = 0 (octave 0) starts from the input: image 0 is its initial blur, of the up-sampled
  // input with first_octave < 0, whose rows the sweep makes too; `grey`, if given, is converted into input_ in the
  // sweep as well. first = 3 with the DoG: DoGs 0 and 1 are made from the (decimated, complete) images 0..2.
  // Images that nothing reads after the sweep are rings (Plane::resize_ring) of a few dozen rows, which stay in
  // cache: the float input (process() makes it a ring when the sweep converts it), the up-sampled input, image 0 of
  // octave 0, the DoGs, and images S+1, S+2 of the last octave. A stage never writes a ring row that a later stage
  // or the extremum search still has to read: it waits for them (the ring sizes above let it run ahead as far as the
  // sweep needs).
  // After each step, on_band(ready) is told how many rows of every DoG exist (of the last image without the DoG);
  // it runs the extremum search on them and returns the first DoG row it may still read.
  // Returns false only if the sweep stalls, which the ring sizes rule out (an internal error).
  template <class OnBand>
  [[nodiscard]] bool blur_sweep(const Kernels& kn, int o, int first, const cv::Mat* grey, bool with_dog,
                                bool last_octave, OnBand&& on_band) {
    enum class Kind : std::uint8_t { convert, upsample, blur, subtract };
    struct Stage {
      Kind kind;
      const Plane* src;   // subtract: a of a - b
      const Plane* src2;  // subtract: b
      Plane* dst;         // the image made (subtract: the DoG)
      const GaussKernel* kernel;
      Plane* dog;  // blur: its DoG too, or nullptr
      int source;  // the stage making src, or -1 if src is complete
      // Source rows read either side of an output row.
      [[nodiscard]] int radius() const { return kernel != nullptr ? kernel->radius() : 0; }
    };
    std::array<Stage, 20> stages{};
    int count = 0;
    int w = 0, h = 0;
    const bool rings = !opt_.whole_planes;
    const int s = opt_.intervals;
    auto ring = [&](Plane& p, int rows) { p.resize_ring(w, h, rings ? rows : h); };
    if (first == 0) {
      const Plane* src = &input_;
      w = input_.width();
      h = input_.height();
      int source = -1;
      if (grey != nullptr) {
        stages[static_cast<std::size_t>(count++)] = {Kind::convert, nullptr, nullptr, &input_, nullptr, nullptr, -1};
        source = count - 1;
      }
      if (opt_.first_octave < 0) {
        w *= 2;
        h *= 2;
        ring(upsampled_, image_ring_rows(initial_kernel_.radius()));
        stages[static_cast<std::size_t>(count++)] = {Kind::upsample, &input_, nullptr, &upsampled_,
                                                     nullptr,        nullptr, -1};
        src = &upsampled_;
        source = count - 1;
      }
      ring(octave_image(o, 0), image_ring_rows(layer_radius(1)));
      stages[static_cast<std::size_t>(count++)] = {Kind::blur,       src,     nullptr, &octave_image(o, 0),
                                                   &initial_kernel_, nullptr, source};
    } else {
      w = octave_image(o, first - 1).width();
      h = octave_image(o, first - 1).height();
      if (with_dog) {
        for (int i = 0; i + 1 < first; ++i) {
          Plane& dog = dog_[static_cast<std::size_t>(i)];
          ring(dog, dog_ring_rows(0));
          stages[static_cast<std::size_t>(count++)] = {
              Kind::subtract, &octave_image(o, i + 1), &octave_image(o, i), &dog, nullptr, nullptr, -1};
        }
      }
    }
    for (int i = std::max(first, 1); i <= s + 2; ++i) {
      Plane& dst = octave_image(o, i);
      if (last_octave && i == s + 1) {
        ring(dst, image_ring_rows(layer_radius(s + 2)));
      } else if (last_octave && i == s + 2) {
        ring(dst, kSweepBand + kBlurRowGroup);  // read by nothing: only its DoG is used
      } else {
        dst.resize(w, h);
      }
      Plane* dog = nullptr;
      if (with_dog) {
        dog = &dog_[static_cast<std::size_t>(i - 1)];
        ring(*dog, dog_ring_rows(radii_after(i - 1)));
      }
      const int source = i > first ? count - 1 : -1;  // image i - 1 made by the previous stage, or complete
      stages[static_cast<std::size_t>(count++)] = {
          Kind::blur, &octave_image(o, i - 1), nullptr, &dst, &layer_kernels_[static_cast<std::size_t>(i - 1)], dog,
          source};
    }
    std::array<int, 20> done{};  // rows made so far, per stage
    int dog_needed = 0;          // first DoG row the extremum search may still read
    for (;;) {
      bool progress = false;
      for (int k = 0; k < count; ++k) {
        const auto uk = static_cast<std::size_t>(k);
        const Stage& st = stages[uk];
        if (done[uk] >= h) continue;
        int limit = std::min(h, done[uk] + kSweepBand);
        if (st.source >= 0) {
          // Output row y reads source rows up to y + radius (and reflected rows below the radius at the top).
          const int made = done[static_cast<std::size_t>(st.source)];
          limit = made >= h ? h : std::max(0, made - st.radius());
        }
        // Ring rows still to be read are not overwritten.
        if (st.dst->ring_rows() < h) {
          for (int c = k + 1; c < count; ++c) {
            const auto uc = static_cast<std::size_t>(c);
            if (stages[uc].source == k && done[uc] < h) {
              limit = std::min(limit, std::max(0, done[uc] - stages[uc].radius()) + st.dst->ring_rows());
            }
          }
        }
        const Plane* dog = st.kind == Kind::subtract ? st.dst : st.dog;
        if (dog != nullptr && dog->ring_rows() < h) limit = std::min(limit, dog_needed + dog->ring_rows());
        if (limit <= done[uk]) continue;
        switch (st.kind) {
          case Kind::convert:
            kn.u8_to_float_rows(grey->ptr<std::uint8_t>(0), static_cast<std::ptrdiff_t>(grey->step[0]), *st.dst,
                                done[uk], limit);
            break;
          case Kind::upsample:
            kn.upsample2x_rows(*st.src, *st.dst, scratch_, done[uk], limit);
            break;
          case Kind::blur:
            kn.gaussian_blur_rows(*st.src, *st.dst, *st.kernel, scratch_, st.dog, done[uk], limit);
            break;
          case Kind::subtract:
            kn.subtract_rows(*st.src, *st.src2, *st.dst, done[uk], limit);
            break;
        }
        done[uk] = limit;
        progress = true;
      }
      int ready = h;  // rows of every DoG (of the last image without them)
      for (int k = 0; k < count; ++k) {
        const Stage& st = stages[static_cast<std::size_t>(k)];
        if (!with_dog || st.dog != nullptr || st.kind == Kind::subtract) {
          ready = std::min(ready, done[static_cast<std::size_t>(k)]);
        }
      }
      const int needed = on_band(ready);
      if (ready >= h) return true;
      if (!progress && needed == dog_needed) return false;
      dog_needed = needed;
    }
  }

  // The extremum search of one row y of octave o over every layer: the extrema refinement keeps, and the mask
  // keeps, appended to candidates_.
  void detect_row(const Kernels& kn, const RefineParams& params, const cv::Mat& mask, int o, float to_input,
                  float origin, float threshold, int w, int y) {
    const int s = opt_.intervals;
    for (int l = 0; l < s; ++l) xs_[static_cast<std::size_t>(l)].clear();
    kn.find_extrema_layers_row(dog_.data(), s, y, kImageBorder, w - kImageBorder, threshold, xs_.data());
    for (int layer = 1; layer <= s; ++layer) {
      for (int x : xs_[static_cast<std::size_t>(layer - 1)]) {
        Candidate cand;
        if (!refine_extremum(dog_, params, layer, y, x, cand)) continue;
        cand.octave = o;
        if (!mask.empty()) {
          const int mx = std::clamp(static_cast<int>(cand.x * to_input + origin + 0.5f), 0, mask.cols - 1);
          const int my = std::clamp(static_cast<int>(cand.y * to_input + origin + 0.5f), 0, mask.rows - 1);
          if (mask.at<std::uint8_t>(my, mx) == 0) continue;
        }
        candidates_.push_back(cand);
      }
    }
  }

  // Stable counting sort of candidates_[first..] by layer (refinement keeps the detection layer): detection order
  // (layer, row, column) as documented, whatever order the search visited the layers in.
  void sort_by_layer(std::size_t first, int layers) {
    std::array<std::size_t, 17> start{};
    for (std::size_t i = first; i < candidates_.size(); ++i) ++start[static_cast<std::size_t>(candidates_[i].layer)];
    std::size_t sum = 0;
    for (int l = 0; l <= layers; ++l) sum += std::exchange(start[static_cast<std::size_t>(l)], sum);
    sorted_.resize(candidates_.size() - first);
    for (std::size_t i = first; i < candidates_.size(); ++i) {
      sorted_[start[static_cast<std::size_t>(candidates_[i].layer)]++] = candidates_[i];
    }
    std::copy(sorted_.begin(), sorted_.end(), candidates_.begin() + static_cast<std::ptrdiff_t>(first));
  }

  [[nodiscard]] std::size_t footprint_bytes() const {
    std::size_t floats = input_.capacity() + upsampled_.capacity() + scratch_.row.capacity();
    for (const auto* planes : {&gauss_, &dog_}) {
      for (const Plane& p : *planes) floats += p.capacity();
    }
    for (const auto& layers : kept_) {
      for (const Plane& p : layers) floats += p.capacity();
    }
    for (const DescriptorScratch& d : desc_scratch_) {
      floats += d.samples.capacity() + d.weights_row.capacity() + d.weights_col.capacity();
    }
    return floats * sizeof(float) + grey_.total() + xs_capacity() * sizeof(int) +
           (candidates_.capacity() + sorted_.capacity()) * sizeof(Candidate) + angles_.capacity() * sizeof(Angles) +
           oriented_.capacity() * sizeof(Oriented);
  }

  Status process(const cv::Mat& image, Features& out, const cv::Mat& mask) {
    out.clear();
    timing_ = {};
    if (image.empty()) return fail(Errc::invalid_argument, "sift: empty image");
    if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3)) {
      return fail(Errc::unsupported, fmt("sift: image type %s unsupported (need CV_8UC1 grey or "
                                         "CV_8UC3 BGR)",
                                         cv::typeToString(image.type()).c_str()));
    }
    if (image.dims != 2 || !large_enough(image.cols, image.rows)) {
      return fail(Errc::invalid_argument, fmt("sift: image %dx%d too small (minimum %dx%d)", image.cols, image.rows,
                                              kMinImageSide, kMinImageSide));
    }
    if (!mask.empty() && (mask.type() != CV_8UC1 || mask.size() != image.size())) {
      return fail(Errc::invalid_argument,
                  fmt("sift: mask %dx%d %s must be CV_8UC1 of the image size %dx%d", mask.cols, mask.rows,
                      cv::typeToString(mask.type()).c_str(), image.cols, image.rows));
    }

    Nanos t = monotonic_ns();
    const Kernels& kn = *kernels_;
    const cv::Mat* grey = &image;
    if (image.channels() == 3) {
      cv::cvtColor(image, grey_, cv::COLOR_BGR2GRAY);
      grey = &grey_;
    }
    // With first_octave >= 0 the grey image is converted in octave 0's sweep, into a ring the initial blur reads. The
    // up-sampling reads its source at half its own row rate, which the sweep's stages do not model: converted whole.
    const bool convert_in_sweep = opt_.first_octave >= 0;
    input_.resize_ring(grey->cols, grey->rows,
                       convert_in_sweep && !opt_.whole_planes ? image_ring_rows(initial_kernel_.radius()) : grey->rows);
    if (!convert_in_sweep) {
      kn.u8_to_float_rows(grey->ptr<std::uint8_t>(0), static_cast<std::ptrdiff_t>(grey->step[0]), input_, 0,
                          grey->rows);
    }
    const int base_octave = std::min(opt_.first_octave, 0);
    // Up-sampled pixel X is input pixel X / 2 - 0.25 (aligned pixel centres), and every octave inherits that.
    const float origin = base_octave < 0 ? -0.25f : 0.f;
    const int skip = skipped_octaves();

    // How many octaves fit.
    int available = 0;
    const int up = opt_.first_octave < 0 ? 2 : 1;
    for (int w = input_.width() * up, h = input_.height() * up; std::min(w, h) >= kMinOctaveSide; w /= 2, h /= 2) {
      ++available;
    }
    const int wanted = opt_.octaves > 0 ? std::min(skip + opt_.octaves, available) : available;
    size_kept(wanted);
    const int s = opt_.intervals;
    const RefineParams params{s, opt_.sigma, opt_.contrast_threshold, opt_.edge_threshold};
    // OpenCV's pre-threshold on the 0..255 scale (floor as in OpenCV).
    const float threshold = std::floor(0.5f * opt_.contrast_threshold / static_cast<float>(s) * 255.f);
    candidates_.clear();
    oriented_.clear();
    timing_.scale_space += monotonic_ns() - t;

    for (int o = 0; o < wanted; ++o) {
      t = monotonic_ns();
      int first_blur = 0;  // octave 0: from the input (see blur_sweep)
      if (o > 0) {
        // Images S, S+1, S+2 of the previous octave have the blur of images 0, 1, 2 of this one (twice the
        // sigma at half the resolution): decimate them instead of blurring again (the sweep makes DoGs 0 and 1 from
        // them: the decimated difference, bit for bit). Increasing order never overwrites a source still needed.
        for (int i = 0; i < 3; ++i) {
          kn.downsample2x(octave_image(o - 1, s + i), octave_image(o, i));
        }
        first_blur = 3;
      }
      const std::size_t first_candidate = candidates_.size();
      const int w = o == 0 ? input_.width() * up : gauss_[0].width();
      const int h = o == 0 ? input_.height() * up : gauss_[0].height();
      const float to_input = std::ldexp(1.f, base_octave + o);
      // Row by row over all layers, following the blur sweep: the rows of the S + 2 DoG images a search reads are
      // those the sweep has just written (still in cache); the layer order is restored below. A row is searched
      // once the rows its refinement may read exist (kRefineRowReach below it).
      int next_row = kImageBorder;
      Nanos detect_ns = 0;
      auto detect_rows = [&](int ready) {
        const int end = ready >= h ? h - kImageBorder : std::min(h - kImageBorder, ready - kRefineRowReach);
        if (next_row < end) {
          const Nanos t0 = monotonic_ns();
          for (; next_row < end; ++next_row) detect_row(kn, params, mask, o, to_input, origin, threshold, w, next_row);
          detect_ns += monotonic_ns() - t0;
        }
        return ready >= h ? h : std::max(0, next_row - kRefineRowReach);  // the rows a search of next_row reads
      };
      // The DoG comes out of the same pass (one sweep over memory less); skipped octaves need no DoG.
      const bool last_octave = o == wanted - 1;
      const cv::Mat* to_convert = o == 0 && convert_in_sweep ? grey : nullptr;
      const bool swept = o >= skip
                             ? blur_sweep(kn, o, first_blur, to_convert, true, last_octave, detect_rows)
                             : blur_sweep(kn, o, first_blur, to_convert, false, last_octave, [h](int) { return h; });
      if (!swept) return fail(Errc::internal, fmt("sift: scale-space sweep of octave %d stalled", o));
      if (o < skip) {
        timing_.scale_space += monotonic_ns() - t;
        continue;
      }
      Nanos t2 = monotonic_ns();
      timing_.scale_space += t2 - t - detect_ns;
      timing_.detection += detect_ns;
      t = t2;

      sort_by_layer(first_candidate, s);
      t2 = monotonic_ns();
      timing_.detection += t2 - t;
      t = t2;

      const auto& kept = kept_[static_cast<std::size_t>(o)];
      // Orientations per candidate into fixed slots, flattened in candidate order afterwards.
      const std::size_t count = candidates_.size() - first_candidate;
      angles_.resize(count);
      auto orient = [&](int, int begin, int end) {
        for (int k = begin; k < end; ++k) {
          const Candidate& cand = candidates_[first_candidate + static_cast<std::size_t>(k)];
          const auto l = static_cast<std::size_t>(cand.layer - 1);
          if (k + 1 < end) {
            const Candidate& next = candidates_[first_candidate + static_cast<std::size_t>(k) + 1];
            const auto nl = static_cast<std::size_t>(next.layer - 1);
            prefetch_orientation_window(kept[nl], next.r, next.c, next.scale);
          }
          Angles& a = angles_[static_cast<std::size_t>(k)];
          a.count = orientations(kept[l], cand.r, cand.c, cand.scale, a.values, kn.orientation_histogram);
        }
      };
      pool_->run(static_cast<int>(count), orient);
      for (std::size_t k = 0; k < count; ++k) {
        for (int a = 0; a < angles_[k].count; ++a) {
          oriented_.push_back({static_cast<int>(first_candidate + k), angles_[k].values[static_cast<std::size_t>(a)]});
        }
      }
      timing_.orientation += monotonic_ns() - t;
    }

    t = monotonic_ns();
    if (opt_.max_keypoints > 0) {
      // Strongest first, ties in detection order: a total order, so std::sort (in place, no allocation, unlike
      // stable_sort) is deterministic.
      for (std::size_t i = 0; i < oriented_.size(); ++i) oriented_[i].seq = static_cast<int>(i);
      std::sort(oriented_.begin(), oriented_.end(), [this](const Oriented& a, const Oriented& b) {
        const float ra = candidates_[static_cast<std::size_t>(a.candidate)].response;
        const float rb = candidates_[static_cast<std::size_t>(b.candidate)].response;
        return ra != rb ? ra > rb : a.seq < b.seq;
      });
      if (oriented_.size() > static_cast<std::size_t>(opt_.max_keypoints)) {
        oriented_.resize(static_cast<std::size_t>(opt_.max_keypoints));
      }
    }
    out.keypoints.resize(oriented_.size());
    out.descriptors.resize(oriented_.size() * kDescriptorBytes);
    auto describe = [&](int worker, int begin, int end) {
      DescriptorScratch& scratch = desc_scratch_[static_cast<std::size_t>(worker)];
      for (auto i = static_cast<std::size_t>(begin); i < static_cast<std::size_t>(end); ++i) {
        const Candidate& cand = candidates_[static_cast<std::size_t>(oriented_[i].candidate)];
        const auto l = static_cast<std::size_t>(cand.layer - 1);
        const auto o = static_cast<std::size_t>(cand.octave);
        const DescriptorGeometry g =
            descriptor_geometry(kept_[o][l], cand.x, cand.y, cand.scale, oriented_[i].angle, scratch);
        float hist[kDescHistLen] = {};
        kn.descriptor_accumulate(kept_[o][l], g, scratch, hist);
        descriptor_finish(hist, out.descriptors.data() + i * kDescriptorBytes);
        const float to_input = std::ldexp(1.f, base_octave + cand.octave);
        Keypoint& kp = out.keypoints[i];
        kp.x = cand.x * to_input + origin;
        kp.y = cand.y * to_input + origin;
        kp.sigma = cand.scale * to_input;
        kp.angle = oriented_[i].angle;
        kp.response = cand.response;
        kp.octave = static_cast<std::int16_t>(base_octave + cand.octave);
        kp.layer = static_cast<std::int16_t>(cand.layer);
      }
    };
    pool_->run(static_cast<int>(oriented_.size()), describe);
    timing_.descriptors += monotonic_ns() - t;
    if (const std::size_t now = footprint_bytes(); now > footprint_) {
      footprint_ = now;
      ++growths_;
    }
    return {};
  }

  SiftOptions opt_;
  Timing timing_;
  std::uint64_t growths_ = 0;

 private:
  struct Oriented {
    int candidate;
    float angle;
    int seq = 0;  // position before the strongest-first sort
  };

  const Kernels* kernels_ = nullptr;
  GaussKernel initial_kernel_;
  std::vector<GaussKernel> layer_kernels_;
  cv::Mat grey_;
  Plane input_, upsampled_;
  std::vector<Plane> gauss_, dog_;
  // [octave][layer - 1]: the Gaussian images of the layers of the octaves asked for, kept for the orientation and
  // descriptor passes (which compute the gradients their windows need from them).
  std::vector<std::vector<Plane>> kept_;
  KernelScratch scratch_;
  std::vector<DescriptorScratch> desc_scratch_;  // one per worker
  std::unique_ptr<WorkerPool> pool_;
  struct Angles {
    std::array<float, kOrientationBins> values;
    int count;
  };
  std::vector<Angles> angles_;
  std::array<std::vector<int>, kMaxIntervals> xs_;  // extremum columns of one row, per layer
  [[nodiscard]] std::size_t xs_capacity() const {
    std::size_t c = 0;
    for (const auto& xs : xs_) c += xs.capacity();
    return c;
  }
  std::vector<Candidate> candidates_;
  std::vector<Candidate> sorted_;  // sort_by_layer's scratch
  std::vector<Oriented> oriented_;
  SiftCapacity capacity_;      // what reserve() was asked for (none: buffers grow on demand)
  std::size_t footprint_ = 0;  // footprint_bytes() after the last growth
};

Sifter::Sifter(SiftOptions options) : impl_(std::make_unique<Impl>(options)) {}
Sifter::~Sifter() = default;
Sifter::Sifter(Sifter&&) noexcept = default;
Sifter& Sifter::operator=(Sifter&&) noexcept = default;

Status Sifter::process(const cv::Mat& image, Features& out, const cv::Mat& mask) {
  if (auto ok = validate(impl_->opt_); !ok) return ok;
  return impl_->process(image, out, mask);
}

const SiftOptions& Sifter::options() const { return impl_->opt_; }

Status Sifter::set_options(const SiftOptions& options) {
  if (auto ok = validate(options); !ok) return ok;
  impl_->configure(options);
  return {};
}

const Sifter::Timing& Sifter::last_timing() const { return impl_->timing_; }

std::size_t Sifter::reserve(const SiftCapacity& capacity) { return impl_->reserve(capacity); }

std::size_t Sifter::footprint_bytes() const { return impl_->footprint_bytes(); }

std::uint64_t Sifter::growths() const { return impl_->growths_; }

}  // namespace rangesift::sift
