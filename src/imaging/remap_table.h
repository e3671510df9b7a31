// A precomputed remap table for one warp (spec + output frame): the source position of every
// output pixel, in OpenCV's fixed-point form (CV_16SC2 integer part + CV_16UC1 1/32-pixel
// fraction index), and the runs of output pixels that see no source pixel (set to zero).
// Built once per (size, λ, centre, fit, direction) and shared read-only between threads.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string_view>
#include <future>
#include <utility>
#include <vector>

#include "imaging/warp_geometry.h"

namespace radmatch::imaging {

enum class Interpolation { Linear, Cubic, Lanczos };
std::optional<Interpolation> parse_interpolation(std::string_view name);
const char* interpolation_name(Interpolation interp);
int to_cv_interpolation(Interpolation interp);

struct EmptySpan {
  int row = 0, x0 = 0, x1 = 0;  // output pixels [x0, x1) of `row`
};

class RemapTable {
 public:
  // The table of the spec's fit mode; `threads` split the rows.
  static RemapTable build(const WarpSpec& spec, int threads = 1);
  // The table of a given output window.
  static RemapTable build(const WarpSpec& spec, const OutputFrame& frame, int threads = 1);

  const WarpSpec& spec() const { return spec_; }
  const OutputFrame& frame() const { return frame_; }
  int64_t empty_pixels() const { return empty_pixels_; }
  size_t bytes() const;

  // dst becomes the output (frame size, src's type); src must have the spec's size.
  // Positions near the source's edges replicate its border; empty pixels are zero.
  void apply(const cv::Mat& src, cv::Mat& dst, Interpolation interp) const;

 private:
  WarpSpec spec_;
  OutputFrame frame_;
  cv::Mat map1_, map2_;  // fixed point; or map1_ CV_32FC2 and map2_ empty for huge sources
  std::vector<EmptySpan> empty_;
  int64_t empty_pixels_ = 0;
};

// Tables by source size, each built once on first use (concurrent users of a size wait for it)
// and kept while the total stays under `max_bytes` (least recently used dropped first).
class RemapTableCache {
 public:
  // spec_for(width, height) gives the warp of a source size, or throws (e.g. InputError for a
  // size the distortion cannot apply to); the error is remembered for that size.
  using SpecFor = std::function<WarpSpec(int width, int height)>;
  RemapTableCache(SpecFor spec_for, int build_threads, size_t max_bytes = size_t{1} << 30);

  std::shared_ptr<const RemapTable> get(int width, int height);

  struct Built {
    WarpSpec spec;
    OutputFrame frame;
    int64_t empty_pixels = 0;
  };
  std::vector<Built> built() const;  // every table built so far, in order

 private:
  struct Entry {
    std::shared_future<std::shared_ptr<const RemapTable>> table;
    uint64_t last_use = 0;
    size_t bytes = 0;  // 0 while building or failed
  };
  void evict_locked(std::pair<int, int> keep);

  SpecFor spec_for_;
  int build_threads_;
  size_t max_bytes_;
  mutable std::mutex mutex_;
  std::map<std::pair<int, int>, Entry> entries_;
  std::vector<Built> built_;
  uint64_t clock_ = 0;
};

}  // namespace radmatch::imaging
