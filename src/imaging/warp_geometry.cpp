#include "imaging/warp_geometry.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>
#include <vector>

#include "io/errors.h"

namespace radmatch::imaging {

std::optional<FitMode> parse_fit_mode(std::string_view name) {
  if (name == "crop") return FitMode::Crop;
  if (name == "full") return FitMode::Full;
  if (name == "same") return FitMode::Same;
  return std::nullopt;
}

const char* fit_mode_name(FitMode fit) {
  switch (fit) {
    case FitMode::Crop: return "crop";
    case FitMode::Full: return "full";
    case FitMode::Same: return "same";
  }
  return "?";
}

namespace {

// FitError's one wording, with the fit modes named by `name`.
std::string fit_error_text(const FitError& e, const std::function<std::string(FitMode)>& name) {
  const std::string instead = "; use " + name(FitMode::Crop) + " or " + name(FitMode::Same);
  switch (e.reason) {
    case FitError::Reason::NoInverseAtCorners:
      return name(e.fit) + ": the distortion (" + e.distortion + ") has no inverse at the image's corners" + instead;
    case FitError::Reason::CanvasTooLarge:
      return name(e.fit) + ": the distortion (" + e.distortion + ") would need a " + std::to_string(e.canvas_width) +
             "x" + std::to_string(e.canvas_height) + " canvas" + instead;
    case FitError::Reason::NothingVisible:
      return name(e.fit) + ": no output pixel sees the image (" + e.distortion + ")";
  }
  return name(e.fit) + ": cannot be applied (" + e.distortion + ")";
}

std::string neutral_fit_name(FitMode m) { return std::string(fit_mode_name(m)) + " fit"; }

}  // namespace

FitError::FitError(FitMode fit_mode, Reason why, std::string distortion_text, int width, int height)
    : InputError(fit_mode_name(fit_mode)), fit(fit_mode), reason(why), distortion(std::move(distortion_text)),
      canvas_width(width), canvas_height(height) {
  static_cast<std::runtime_error&>(*this) = std::runtime_error(fit_error_text(*this, neutral_fit_name));
}

std::string FitError::message(const std::function<std::string(FitMode)>& name) const {
  return fit_error_text(*this, name);
}

std::optional<Eigen::Vector2d> source_position(const WarpSpec& spec, const Eigen::Vector2d& plane_px) {
  return spec.direction == WarpDirection::Undistort ? spec.camera.distort_px(plane_px)
                                                    : spec.camera.undistort_px(plane_px);
}

std::optional<Eigen::Vector2d> plane_position(const WarpSpec& spec, const Eigen::Vector2d& source_px) {
  return spec.direction == WarpDirection::Undistort ? spec.camera.undistort_px(source_px)
                                                    : spec.camera.distort_px(source_px);
}

namespace {

struct Box {
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0;
  double x1 = -std::numeric_limits<double>::infinity(), y1 = x1;
  void add(const Eigen::Vector2d& p) {
    x0 = std::min(x0, p.x());
    y0 = std::min(y0, p.y());
    x1 = std::max(x1, p.x());
    y1 = std::max(y1, p.y());
  }
};

std::string describe(const WarpSpec& spec) {
  char text[160];
  std::snprintf(text, sizeof text, "lambda %.6g, centre (%.1f, %.1f), %dx%d", spec.camera.lambda, spec.camera.center.x(),
                spec.camera.center.y(), spec.camera.width, spec.camera.height);
  return text;
}

// The image of the source's outline (its pixel area's edges, every quarter pixel) on the
// output plane. The map is radial and monotone in the radius, so the outline's image bounds
// the image of the whole source. `complete` is false where some edge point has no image.
Box outline_image(const WarpSpec& spec, bool* complete) {
  const DivisionCamera& cam = spec.camera;
  const double x0 = -0.5, y0 = -0.5, x1 = cam.width - 0.5, y1 = cam.height - 0.5;
  const double step = 0.25;
  Box box;
  *complete = true;
  auto visit = [&](double x, double y) {
    const auto p = plane_position(spec, Eigen::Vector2d(x, y));
    if (p) box.add(*p); else *complete = false;
  };
  for (double x = x0; x < x1 + step; x += step) {
    visit(std::min(x, x1), y0);
    visit(std::min(x, x1), y1);
  }
  for (double y = y0; y < y1 + step; y += step) {
    visit(x0, std::min(y, y1));
    visit(x1, std::min(y, y1));
  }
  return box;
}

// Pixels [first, last] of the output plane that cover the plane interval [lo, hi]
// (pixel k covers [k − ½, k + ½]).
void covering_pixels(double lo, double hi, long* first, long* last) {
  const double eps = 1e-6;
  *first = static_cast<long>(std::floor(lo + 0.5 + eps));
  *last = static_cast<long>(std::ceil(hi - 0.5 - eps));
}

OutputFrame frame_from_box(const Box& box) {
  long fx, lx, fy, ly;
  covering_pixels(box.x0, box.x1, &fx, &lx);
  covering_pixels(box.y0, box.y1, &fy, &ly);
  OutputFrame f;
  f.offset = Eigen::Vector2i(static_cast<int>(fx), static_cast<int>(fy));
  f.width = static_cast<int>(lx - fx + 1);
  f.height = static_cast<int>(ly - fy + 1);
  return f;
}

OutputFrame fit_full(const WarpSpec& spec) {
  bool complete = false;
  const Box box = outline_image(spec, &complete);
  if (!complete)
    throw FitError(FitMode::Full, FitError::Reason::NoInverseAtCorners, describe(spec));
  const OutputFrame f = frame_from_box(box);
  if (f.width > kMaxCanvasFactor * spec.camera.width || f.height > kMaxCanvasFactor * spec.camera.height)
    throw FitError(FitMode::Full, FitError::Reason::CanvasTooLarge, describe(spec), f.width, f.height);
  return f;
}

// The largest all-true axis-aligned rectangle of a binary grid given row by row, by the
// histogram-and-stack method: heights[x] = run of valid pixels ending at the current row; the
// largest rectangle under each row's histogram is found in one pass with a stack of
// increasing heights. O(width·height) time, O(width) memory.
struct RectSearch {
  std::vector<int> heights, stack;
  long best_area = 0;
  int best_x = 0, best_y = 0, best_w = 0, best_h = 0;

  explicit RectSearch(int width) : heights(width + 1, 0) { stack.reserve(width + 1); }

  void add_row(int y, const std::vector<unsigned char>& valid) {
    const int w = static_cast<int>(valid.size());
    for (int x = 0; x < w; ++x) heights[x] = valid[x] ? heights[x] + 1 : 0;
    heights[w] = 0;  // sentinel that empties the stack
    stack.clear();
    for (int x = 0; x <= w; ++x) {
      while (!stack.empty() && heights[stack.back()] >= heights[x]) {
        const int h = heights[stack.back()];
        stack.pop_back();
        const int left = stack.empty() ? 0 : stack.back() + 1;
        const long area = static_cast<long>(h) * (x - left);
        if (area > best_area) {
          best_area = area;
          best_x = left;
          best_w = x - left;
          best_h = h;
          best_y = y - h + 1;
        }
      }
      stack.push_back(x);
    }
  }
};

OutputFrame fit_crop(const WarpSpec& spec) {
  const DivisionCamera& cam = spec.camera;
  bool complete = false;
  Box box = outline_image(spec, &complete);
  // Search no further than the canvas cap around the centre (also where the outline's image
  // is unbounded).
  const double half_w = 0.5 * kMaxCanvasFactor * cam.width, half_h = 0.5 * kMaxCanvasFactor * cam.height;
  Box cap;
  cap.add(cam.center - Eigen::Vector2d(half_w, half_h));
  cap.add(cam.center + Eigen::Vector2d(half_w, half_h));
  if (!complete) box = cap;
  box.x0 = std::max(box.x0, cap.x0);
  box.y0 = std::max(box.y0, cap.y0);
  box.x1 = std::min(box.x1, cap.x1);
  box.y1 = std::min(box.y1, cap.y1);
  const OutputFrame canvas = frame_from_box(box);
  if (canvas.width <= 0 || canvas.height <= 0)
    throw FitError(FitMode::Crop, FitError::Reason::NothingVisible, describe(spec));

  const PlaneToSource map(spec);
  RectSearch search(canvas.width);
  std::vector<unsigned char> valid(canvas.width);
  for (int y = 0; y < canvas.height; ++y) {
    const double py = y + canvas.offset.y();
    for (int x = 0; x < canvas.width; ++x) {
      double sx, sy;
      valid[x] = map(x + canvas.offset.x(), py, sx, sy) && inside_source(cam, sx, sy);
    }
    search.add_row(y, valid);
  }
  if (search.best_area == 0) throw FitError(FitMode::Crop, FitError::Reason::NothingVisible, describe(spec));
  OutputFrame f;
  f.offset = canvas.offset + Eigen::Vector2i(search.best_x, search.best_y);
  f.width = search.best_w;
  f.height = search.best_h;
  return f;
}

}  // namespace

OutputFrame fit_output_frame(const WarpSpec& spec) {
  switch (spec.fit) {
    case FitMode::Same: {
      OutputFrame f;
      f.width = spec.camera.width;
      f.height = spec.camera.height;
      return f;
    }
    case FitMode::Full: return fit_full(spec);
    case FitMode::Crop: return fit_crop(spec);
  }
  throw InputError("unknown fit mode");
}

}  // namespace radmatch::imaging
