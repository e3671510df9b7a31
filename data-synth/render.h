// Rendered image pairs of a data-synth scene, so that the whole pipeline (detection,
// matching, estimation) can be tested against known λ, F and H.
//
// The scene's 3D structure is made of textured planar surfaces in camera 1's frame: for
// `plane` the scene's plane; for `rotation` a far plane facing camera 1 (any structure does
// under a pure rotation); for `general` a room (back wall, floor, ceiling, side walls) with three
// boxes at different depths, so the truth F holds at every pixel and H holds nowhere; for
// `static` a back wall and three boxes within the depths of its max_motion_px (3.5–6.5). Each camera's pixels are undistorted
// with its λ (division model), cast as rays, and shaded by the first surface hit; the texture
// is blocky value noise over four octaves (cells of 0.4 down to 0.05 scene units, each octave's
// grid turned by its own angle), so it has corners of many shapes at several scales; each pixel averages a supersampling grid.
#pragma once

#include <opencv2/core.hpp>
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "data-synth/synth.h"

namespace radmatch::synth {

// A rectangle (or with half sizes ≤ 0 an infinite plane) in camera 1's frame.
struct Surface {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d e1 = Eigen::Vector3d::UnitX(), e2 = Eigen::Vector3d::UnitY();  // orthonormal, in the plane
  double half_u = 0.0, half_v = 0.0;
  uint64_t texture_seed = 0;
  double brightness = 1.0;
  Eigen::Vector3d normal() const { return e1.cross(e2); }
};

std::vector<Surface> scene_surfaces(const SceneTruth& truth);

struct Hit {
  int surface = -1;
  double t = 0.0;  // ray parameter: the point is origin + t·direction
};
// The first surface a ray meets (t > 1e-9); nullopt when it meets none.
std::optional<Hit> cast_ray(const std::vector<Surface>& surfaces, const Eigen::Vector3d& origin,
                            const Eigen::Vector3d& direction);

// One camera: its division model, normalised focal length and pose in the scene's frame.
struct View {
  DivisionCamera cam;
  double focal_n = 1.0;                                      // focal length / cam.scale
  Eigen::Matrix3d to_world = Eigen::Matrix3d::Identity();  // camera → scene frame
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();          // in the scene's frame
  // The ray (scene frame, not unit) through a pixel; nullopt outside the model's domain.
  std::optional<Eigen::Vector3d> ray(const Eigen::Vector2d& px) const;
  // The pixel of a scene point (not checked against the image's size); nullopt behind the
  // camera or outside the model's domain.
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& X) const;
};

struct RenderOptions {
  int supersample = 3;       // samples per pixel along each axis
  double noise_grey = 1.0;   // σ of Gaussian noise on each channel, grey levels
};

struct RenderedScene {
  cv::Mat image1, image2;          // 8-bit BGR, sizes of the scene parameters
  std::vector<Surface> surfaces;
  std::vector<Correspondence> matches;  // true correspondences of rendered points, per params
};

// The view's image (8-bit BGR, cam's size), each pixel the mean of supersample² rays shaded by
// the first surface they meet; Gaussian grey noise drawn from `noise_seed`.
cv::Mat render_view(const View& view, const std::vector<Surface>& surfaces, const RenderOptions& options,
                    uint64_t noise_seed);

// The truth's params give n, noise and outliers for the correspondences (points of image 1
// whose surface point is seen, unoccluded, inside image 2). Deterministic for the truth.
RenderedScene render_scene(const SceneTruth& truth, const RenderOptions& options = {});

// Writes DIR/image1.EXT and DIR/image2.EXT (EXT png or jpg, JPEG at `jpeg_quality`) besides
// what write_scene writes (matches.txt: the rendered correspondences, truth.json).
void write_rendered_scene(const std::string& dir, const Scene& scene, const RenderedScene& rendered,
                          const std::string& ext = "png", int jpeg_quality = 92);

}  // namespace radmatch::synth
