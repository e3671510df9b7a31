#include "imaging/remap_table.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <thread>

namespace radmatch::imaging {

std::optional<Interpolation> parse_interpolation(std::string_view name) {
  if (name == "linear") return Interpolation::Linear;
  if (name == "cubic") return Interpolation::Cubic;
  if (name == "lanczos") return Interpolation::Lanczos;
  return std::nullopt;
}

const char* interpolation_name(Interpolation interp) {
  switch (interp) {
    case Interpolation::Linear: return "linear";
    case Interpolation::Cubic: return "cubic";
    case Interpolation::Lanczos: return "lanczos";
  }
  return "?";
}

int to_cv_interpolation(Interpolation interp) {
  switch (interp) {
    case Interpolation::Linear: return cv::INTER_LINEAR;
    case Interpolation::Cubic: return cv::INTER_CUBIC;
    case Interpolation::Lanczos: return cv::INTER_LANCZOS4;
  }
  return cv::INTER_LINEAR;
}

namespace {

// OpenCV's fixed-point maps resolve 1/INTER_TAB_SIZE of a pixel and store the integer part
// in 16 bits: sources wider or taller than this use float maps.
constexpr int kTab = cv::INTER_TAB_SIZE;
constexpr int kMaxFixedPointSide = 32000;

// Fills rows [y0, y1) of the maps and appends those rows' empty runs to `empty`.
void fill_rows(const WarpSpec& spec, const OutputFrame& frame, bool fixed, int y0, int y1, cv::Mat& map1,
               cv::Mat& map2, std::vector<EmptySpan>& empty) {
  const PlaneToSource to_source(spec);
  const DivisionCamera& cam = spec.camera;
  for (int y = y0; y < y1; ++y) {
    const double py = y + frame.offset.y();
    int run_start = -1;
    for (int x = 0; x < frame.width; ++x) {
      double sx = 0, sy = 0;
      const bool ok = to_source(x + frame.offset.x(), py, sx, sy) && inside_source(cam, sx, sy);
      if (!ok) {
        if (run_start < 0) run_start = x;
        sx = sy = 0;  // any position inside; the pixel is cleared after remapping
      } else if (run_start >= 0) {
        empty.push_back({y, run_start, x});
        run_start = -1;
      }
      if (fixed) {
        // cv::convertMaps' encoding: round to 1/32 pixel, integer part and fraction index.
        const int ix = cvRound(sx * kTab), iy = cvRound(sy * kTab);
        short* m1 = map1.ptr<short>(y) + 2 * x;
        m1[0] = static_cast<short>(ix >> 5);
        m1[1] = static_cast<short>(iy >> 5);
        map2.ptr<unsigned short>(y)[x] = static_cast<unsigned short>((iy & (kTab - 1)) * kTab + (ix & (kTab - 1)));
      } else {
        float* m = map1.ptr<float>(y) + 2 * x;
        m[0] = static_cast<float>(sx);
        m[1] = static_cast<float>(sy);
      }
    }
    if (run_start >= 0) empty.push_back({y, run_start, frame.width});
  }
}

}  // namespace

RemapTable RemapTable::build(const WarpSpec& spec, int threads) { return build(spec, fit_output_frame(spec), threads); }

RemapTable RemapTable::build(const WarpSpec& spec, const OutputFrame& frame, int threads) {
  static_assert(kTab == 32, "the fixed-point encoding below assumes 5 fraction bits");
  RemapTable t;
  t.spec_ = spec;
  t.frame_ = frame;
  const bool fixed = std::max(spec.camera.width, spec.camera.height) <= kMaxFixedPointSide;
  if (fixed) {
    t.map1_.create(frame.height, frame.width, CV_16SC2);
    t.map2_.create(frame.height, frame.width, CV_16UC1);
  } else {
    t.map1_.create(frame.height, frame.width, CV_32FC2);
  }
  const int n = std::clamp(threads, 1, std::max(1, frame.height / 64));
  std::vector<std::vector<EmptySpan>> spans(n);
  std::vector<std::thread> workers;
  for (int k = 0; k < n; ++k) {
    const int y0 = static_cast<int>(static_cast<int64_t>(frame.height) * k / n);
    const int y1 = static_cast<int>(static_cast<int64_t>(frame.height) * (k + 1) / n);
    auto job = [&, k, y0, y1] { fill_rows(spec, frame, fixed, y0, y1, t.map1_, t.map2_, spans[k]); };
    if (k + 1 < n) workers.emplace_back(job); else job();
  }
  for (auto& w : workers) w.join();
  for (auto& s : spans) {
    for (const EmptySpan& e : s) t.empty_pixels_ += e.x1 - e.x0;
    t.empty_.insert(t.empty_.end(), s.begin(), s.end());
  }
  return t;
}

size_t RemapTable::bytes() const {
  return map1_.total() * map1_.elemSize() + map2_.total() * map2_.elemSize() + empty_.size() * sizeof(EmptySpan);
}

void RemapTable::apply(const cv::Mat& src, cv::Mat& dst, Interpolation interp) const {
  CV_Assert(src.cols == spec_.camera.width && src.rows == spec_.camera.height);
  cv::remap(src, dst, map1_, map2_, to_cv_interpolation(interp), cv::BORDER_REPLICATE);  // map2_ empty: float map
  const size_t pixel = dst.elemSize();
  for (const EmptySpan& e : empty_) std::memset(dst.ptr(e.row) + e.x0 * pixel, 0, (e.x1 - e.x0) * pixel);
}

RemapTableCache::RemapTableCache(SpecFor spec_for, int build_threads, size_t max_bytes)
    : spec_for_(std::move(spec_for)), build_threads_(build_threads), max_bytes_(max_bytes) {}

std::shared_ptr<const RemapTable> RemapTableCache::get(int width, int height) {
  const std::pair<int, int> key(width, height);
  std::unique_lock lock(mutex_);
  auto it = entries_.find(key);
  if (it != entries_.end()) {
    it->second.last_use = ++clock_;
    auto future = it->second.table;
    lock.unlock();
    return future.get();  // waits while another thread builds it; rethrows a remembered error
  }
  std::promise<std::shared_ptr<const RemapTable>> promise;
  entries_[key] = Entry{promise.get_future().share(), ++clock_, 0};
  lock.unlock();
  std::shared_ptr<const RemapTable> table;
  try {
    table = std::make_shared<const RemapTable>(RemapTable::build(spec_for_(width, height), build_threads_));
  } catch (...) {
    promise.set_exception(std::current_exception());
    throw;
  }
  promise.set_value(table);
  lock.lock();
  entries_[key].bytes = table->bytes();
  const bool seen = std::any_of(built_.begin(), built_.end(), [&](const Built& b) {
    return b.spec.camera.width == width && b.spec.camera.height == height;
  });
  if (!seen) built_.push_back({table->spec(), table->frame(), table->empty_pixels()});
  evict_locked(key);
  return table;
}

void RemapTableCache::evict_locked(std::pair<int, int> keep) {
  for (;;) {
    size_t total = 0;
    auto oldest = entries_.end();
    for (auto it = entries_.begin(); it != entries_.end(); ++it) {
      total += it->second.bytes;
      if (it->second.bytes > 0 && it->first != keep && (oldest == entries_.end() || it->second.last_use < oldest->second.last_use))
        oldest = it;
    }
    if (total <= max_bytes_ || oldest == entries_.end()) return;
    entries_.erase(oldest);  // users still holding the table keep it alive
  }
}

std::vector<RemapTableCache::Built> RemapTableCache::built() const {
  std::lock_guard lock(mutex_);
  return built_;
}

}  // namespace radmatch::imaging
