#include "segment/external_boxes.hpp"

#include <algorithm>
#include <cstring>

namespace rangesift::segment {
namespace {

inline std::uint64_t load8(const std::uint8_t* p) noexcept {
  std::uint64_t v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

inline bool has_zero_byte(std::uint64_t v) noexcept {
  return ((v - 0x0101010101010101ULL) & ~v & 0x8080808080808080ULL) != 0;
}

}  // namespace

void ExternalBoxes::reserve_for(cv::Size size) {
  if (size.width <= sized_for_.width && size.height <= sized_for_.height) return;
  sized_for_ = cv::Size(std::max(size.width, sized_for_.width), std::max(size.height, sized_for_.height));
  // Worst case per row: ceil(w/2) foreground runs and one more gap run than that.
  const auto rows = static_cast<std::size_t>(sized_for_.height);
  const auto per_row = static_cast<std::size_t>(sized_for_.width) / 2 + 2;
  const std::size_t runs = rows * per_row;
  fg_.reserve(runs);
  bg_.reserve(runs);
  fg_parent_.reserve(runs);
  bg_parent_.reserve(runs);
  bg_outer_.reserve(runs);
  fg_outer_.reserve(runs);
  order_.reserve(runs);
  root_box_.reserve(runs);
  fg_row_.reserve(rows + 1);
  bg_row_.reserve(rows + 1);
}

int ExternalBoxes::find_root(std::vector<int>& parent, int i) noexcept {
  while (parent[static_cast<std::size_t>(i)] != i) {
    auto& p = parent[static_cast<std::size_t>(i)];
    p = parent[static_cast<std::size_t>(p)];  // path halving
    i = p;
  }
  return i;
}

void ExternalBoxes::unite(std::vector<int>& parent, int a, int b) noexcept {
  a = find_root(parent, a);
  b = find_root(parent, b);
  // The lower index (earlier in raster order) becomes the root, so a root is its region's first run.
  if (a < b) {
    parent[static_cast<std::size_t>(b)] = a;
  } else if (b < a) {
    parent[static_cast<std::size_t>(a)] = b;
  }
}

void ExternalBoxes::find(const cv::Mat& mask, std::vector<cv::Rect>& out) {
  out.clear();
  const int rows = mask.rows, cols = mask.cols;
  if (rows <= 0 || cols <= 0) return;
  reserve_for(mask.size());
  fg_.clear();
  bg_.clear();
  fg_row_.clear();
  bg_row_.clear();

  // 1. Runs, row by row: foreground runs and the gap runs between them (a row without foreground is one gap).
  for (int y = 0; y < rows; ++y) {
    fg_row_.push_back(static_cast<int>(fg_.size()));
    bg_row_.push_back(static_cast<int>(bg_.size()));
    const std::uint8_t* p = mask.ptr<std::uint8_t>(y);
    int x = 0;
    while (x < cols) {
      const int start = x;
      if (p[x] != 0) {
        while (x + 8 <= cols && !has_zero_byte(load8(p + x))) x += 8;  // long runs: 8 pixels per step
        while (x < cols && p[x] != 0) ++x;
        const int left = start > 0 ? static_cast<int>(bg_.size()) - 1 : -1;
        const int right = x < cols ? static_cast<int>(bg_.size()) : -1;  // the gap that follows (pushed next)
        fg_.push_back(Run{start, x - 1, y, left, right});
      } else {
        while (x + 8 <= cols && load8(p + x) == 0) x += 8;
        while (x < cols && p[x] == 0) ++x;
        bg_.push_back(Run{start, x - 1, y, -1, -1});
      }
    }
  }
  fg_row_.push_back(static_cast<int>(fg_.size()));
  bg_row_.push_back(static_cast<int>(bg_.size()));
  if (fg_.empty()) return;

  // 2. Union-find: foreground runs 8-connected to the previous row, gap runs 4-connected.
  const int nfg = static_cast<int>(fg_.size()), nbg = static_cast<int>(bg_.size());
  fg_parent_.resize(static_cast<std::size_t>(nfg));
  bg_parent_.resize(static_cast<std::size_t>(nbg));
  for (int i = 0; i < nfg; ++i) fg_parent_[static_cast<std::size_t>(i)] = i;
  for (int i = 0; i < nbg; ++i) bg_parent_[static_cast<std::size_t>(i)] = i;
  auto link_rows = [](const std::vector<Run>& runs, std::vector<int>& parent, int a0, int a1, int b0, int b1,
                      int grow) {
    int i = a0, j = b0;
    while (i < a1 && j < b1) {
      const Run& a = runs[static_cast<std::size_t>(i)];
      const Run& b = runs[static_cast<std::size_t>(j)];
      if (a.x0 <= b.x1 + grow && b.x0 <= a.x1 + grow) unite(parent, i, j);
      if (a.x1 < b.x1) {
        ++i;
      } else {
        ++j;
      }
    }
  };
  for (int y = 1; y < rows; ++y) {
    const auto u = static_cast<std::size_t>(y);
    link_rows(fg_, fg_parent_, fg_row_[u - 1], fg_row_[u], fg_row_[u], fg_row_[u + 1], 1);
    link_rows(bg_, bg_parent_, bg_row_[u - 1], bg_row_[u], bg_row_[u], bg_row_[u + 1], 0);
  }

  // 3. The outer background: every gap run connected to one on the image border (findContours pads with zeros).
  bg_outer_.assign(static_cast<std::size_t>(nbg), 0);
  for (int i = 0; i < nbg; ++i) {
    const Run& r = bg_[static_cast<std::size_t>(i)];
    if (r.y == 0 || r.y == rows - 1 || r.x0 == 0 || r.x1 == cols - 1) {
      bg_outer_[static_cast<std::size_t>(find_root(bg_parent_, i))] = 1;
    }
  }
  auto outer_gap = [&](int g) { return g >= 0 && bg_outer_[static_cast<std::size_t>(find_root(bg_parent_, g))]; };

  // 4. Per region: bounding box, first-run order, and whether it touches the border or the outer background.
  fg_outer_.assign(static_cast<std::size_t>(nfg), 0);
  root_box_.resize(static_cast<std::size_t>(nfg));
  order_.clear();
  for (int i = 0; i < nfg; ++i) {
    const Run& r = fg_[static_cast<std::size_t>(i)];
    const int root = find_root(fg_parent_, i);
    cv::Rect& b = root_box_[static_cast<std::size_t>(root)];  // x, y = min; width, height = max (inclusive)
    if (root == i) {
      order_.push_back(i);
      b = cv::Rect(r.x0, r.y, r.x1, r.y);
    } else {
      b.x = std::min(b.x, r.x0);
      b.width = std::max(b.width, r.x1);
      b.height = std::max(b.height, r.y);
    }
    auto& outer = fg_outer_[static_cast<std::size_t>(root)];
    if (outer) continue;
    if (r.y == 0 || r.y == rows - 1 || r.x0 == 0 || r.x1 == cols - 1 || outer_gap(r.left) || outer_gap(r.right)) {
      outer = 1;
      continue;
    }
    // Gap runs directly above and below (4-adjacent).
    for (int dy : {-1, 1}) {
      const auto row = static_cast<std::size_t>(r.y + dy);
      for (int g = bg_row_[row]; g < bg_row_[row + 1]; ++g) {
        const Run& gr = bg_[static_cast<std::size_t>(g)];
        if (gr.x0 > r.x1) break;
        if (gr.x1 >= r.x0 && outer_gap(g)) {
          outer = 1;
          break;
        }
      }
      if (outer) break;
    }
  }

  if (out.capacity() < order_.size()) out.reserve(fg_.capacity());  // the worst case once, not per frame
  // 5. findContours lists the regions in reverse order of discovery (its raster scan finds each at its first pixel).
  for (auto it = order_.rbegin(); it != order_.rend(); ++it) {
    if (!fg_outer_[static_cast<std::size_t>(*it)]) continue;
    const cv::Rect& b = root_box_[static_cast<std::size_t>(*it)];
    out.push_back(cv::Rect(b.x, b.y, b.width - b.x + 1, b.height - b.y + 1));
  }
}

}  // namespace rangesift::segment
