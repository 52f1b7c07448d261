#pragma once
// Fuser (thesis 8.1.1): pairs frames of two unsynchronised cameras. Keeps the two newest frames of each stream and,
// once both streams have produced a fresh frame since the last output, publishes the held pair with the smallest
// |t(colour) - t(range)|. Beyond the thesis: a maximum pairing gap and per-stream counters, so that a dying or
// drifting camera shows up in the stats instead of as silently stale pairs.
//
// A plain stage: no threads, no allocation (frames are held by value in fixed slots).
#include <array>
#include <concepts>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>

#include "base/clock.hpp"

namespace rangesift::fusion {

enum class Stream : std::uint8_t { colour, range };

struct FuserOptions {
  Nanos max_gap_ns = 0;  // 0 = unlimited; a best pair farther apart is not published (counted in rejected_gap)
};

struct FuserStats {
  std::uint64_t published = 0;        // pairs handed out
  std::uint64_t rejected_gap = 0;     // publish attempts whose best pair exceeded max_gap_ns
  std::uint64_t colour_in = 0;        // frames received per stream
  std::uint64_t range_in = 0;
  std::uint64_t colour_unpaired = 0;  // frames evicted (a newer one arrived) without ever being in a published pair
  std::uint64_t range_unpaired = 0;
  std::uint64_t colour_paired = 0;    // distinct frames that went out in at least one pair
  std::uint64_t range_paired = 0;
  // Invariant (tested): <stream>_in == <stream>_paired + <stream>_unpaired + Fuser::pending(<stream>).
};

std::string to_string(const FuserStats& s);

// A frame the fuser can hand out while still holding it: either ref-counted (`share()`, e.g. PooledBuffer) or copyable.
template <class F>
concept Shareable = requires(const F& f) {
  { f.share() } -> std::same_as<F>;
};
template <class F>
concept FuserFrame = std::movable<F> && std::default_initializable<F> &&
                     (Shareable<F> || std::copy_constructible<F>);

template <FuserFrame Frame>
class Fuser {
 public:
  struct Pair {
    Frame colour;
    Frame range;
    Nanos gap_ns;  // |t(colour) - t(range)|
  };

  explicit Fuser(FuserOptions options) : options_(options) {}

  // Takes a frame of stream `s` that arrived at `t_arrival_ns` (CLOCK_MONOTONIC). Returns a pair when both streams have
  // produced a fresh frame since the last publication (or rejection) and the best pair is within max_gap_ns.
  std::optional<Pair> process(Stream s, Frame frame, Nanos t_arrival_ns) {
    auto& held = slots(s);
    const bool colour = s == Stream::colour;
    ++(colour ? stats_.colour_in : stats_.range_in);
    // Slot 0 is the newest. The evicted slot-1 frame is counted if it never went out.
    if (held[1].valid && !held[1].paired) ++(colour ? stats_.colour_unpaired : stats_.range_unpaired);
    held[1] = std::move(held[0]);
    held[0].frame = std::move(frame);
    held[0].t_ns = t_arrival_ns;
    held[0].seq = next_seq_++;
    held[0].valid = true;
    held[0].paired = false;
    (colour ? fresh_colour_ : fresh_range_) = true;
    if (!fresh_colour_ || !fresh_range_) return std::nullopt;
    return try_publish();
  }

  [[nodiscard]] const FuserStats& stats() const noexcept { return stats_; }
  [[nodiscard]] const FuserOptions& options() const noexcept { return options_; }

  // Held frames of stream `s` that have not been in any published pair yet.
  [[nodiscard]] unsigned pending(Stream s) const noexcept {
    unsigned n = 0;
    for (const auto& h : slots(s)) n += (h.valid && !h.paired) ? 1u : 0u;
    return n;
  }

  // Drops every held frame (e.g. a camera restarted); held, never-paired frames count as unpaired.
  void reset() noexcept {
    for (Stream s : {Stream::colour, Stream::range}) {
      for (auto& h : slots(s)) {
        if (h.valid && !h.paired) ++(s == Stream::colour ? stats_.colour_unpaired : stats_.range_unpaired);
        h = Held{};
      }
    }
    fresh_colour_ = fresh_range_ = false;
    published_count_ = 0;
  }

 private:
  struct Held {
    Frame frame{};
    Nanos t_ns = 0;
    std::uint64_t seq = 0;  // unique per frame across both streams; identifies published pairs
    bool valid = false;
    bool paired = false;
  };
  using Slots = std::array<Held, 2>;

  static Frame duplicate(const Frame& f) {
    if constexpr (Shareable<Frame>) {
      return f.share();
    } else {
      return Frame(f);
    }
  }

  Slots& slots(Stream s) noexcept { return s == Stream::colour ? colour_ : range_; }
  const Slots& slots(Stream s) const noexcept { return s == Stream::colour ? colour_ : range_; }

  [[nodiscard]] bool already_published(std::uint64_t c, std::uint64_t r) const noexcept {
    for (unsigned i = 0; i < published_count_; ++i) {
      if (published_[i].first == c && published_[i].second == r) return true;
    }
    return false;
  }

  void remember(std::uint64_t c, std::uint64_t r) noexcept {
    // Only pairs of currently held frames can recur; at most 2x2 of them exist, so 4 entries suffice. Drop entries
    // that reference evicted frames first.
    unsigned w = 0;
    for (unsigned i = 0; i < published_count_; ++i) {
      const auto& p = published_[i];
      const bool held = (p.first == colour_[0].seq || p.first == colour_[1].seq) &&
                        (p.second == range_[0].seq || p.second == range_[1].seq);
      if (held) published_[w++] = p;
    }
    published_count_ = w;
    if (published_count_ < published_.size()) published_[published_count_++] = {c, r};
  }

  std::optional<Pair> try_publish() {
    int best_c = -1;
    int best_r = -1;
    Nanos best_gap = 0;
    for (int ci = 0; ci < 2; ++ci) {
      const Held& c = colour_[ci];
      if (!c.valid) continue;
      for (int ri = 0; ri < 2; ++ri) {
        const Held& r = range_[ri];
        if (!r.valid || already_published(c.seq, r.seq)) continue;
        const Nanos gap = c.t_ns > r.t_ns ? c.t_ns - r.t_ns : r.t_ns - c.t_ns;
        if (best_c < 0 || gap < best_gap) {
          best_c = ci;
          best_r = ri;
          best_gap = gap;
        }
      }
    }
    fresh_colour_ = fresh_range_ = false;
    // Both streams have a frame that was never published, so a new pair always exists; kept as a guard.
    if (best_c < 0) return std::nullopt;
    if (options_.max_gap_ns > 0 && best_gap > options_.max_gap_ns) {
      ++stats_.rejected_gap;
      return std::nullopt;
    }
    Held& c = colour_[best_c];
    Held& r = range_[best_r];
    if (!c.paired) ++stats_.colour_paired;
    if (!r.paired) ++stats_.range_paired;
    c.paired = r.paired = true;
    remember(c.seq, r.seq);
    ++stats_.published;
    return Pair{duplicate(c.frame), duplicate(r.frame), best_gap};
  }

  FuserOptions options_;
  FuserStats stats_{};
  Slots colour_{};
  Slots range_{};
  std::array<std::pair<std::uint64_t, std::uint64_t>, 4> published_{};
  unsigned published_count_ = 0;
  std::uint64_t next_seq_ = 1;
  bool fresh_colour_ = false;
  bool fresh_range_ = false;
};

}  // namespace rangesift::fusion
