#include "imaging/warp_image.h"

#include "io/errors.h"

namespace radmatch::imaging {

std::optional<Eigen::Vector2d> WarpedImage::map_point(const Eigen::Vector2d& source_px) const {
  const auto p = plane_position(spec, source_px);
  if (!p) return std::nullopt;
  return Eigen::Vector2d(*p - frame.offset.cast<double>());
}

WarpedImage warp_image(const cv::Mat& image, const WarpSpec& spec, Interpolation interp) {
  WarpedImage w;
  const RemapTable table = RemapTable::build(spec, cv::getNumThreads());
  w.spec = spec;
  w.frame = table.frame();
  table.apply(image, w.image, interp);
  return w;
}

WarpedImage undistort_whole_image(const cv::Mat& image, const DivisionCamera& camera) {
  WarpSpec spec;
  spec.camera = camera;
  spec.direction = WarpDirection::Undistort;
  spec.fit = FitMode::Full;
  try {
    return warp_image(image, spec);
  } catch (const InputError&) {
    spec.fit = FitMode::Same;
    return warp_image(image, spec);
  }
}

}  // namespace radmatch::imaging
