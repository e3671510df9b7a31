#include "data-synth/render.h"

#include <opencv2/imgcodecs.hpp>  // IMWRITE_* constants only

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "data-synth/rng.h"
#include "imaging/codecs.h"
#include "io/atomic_file.h"

namespace radmatch::synth {

namespace {

uint64_t splitmix(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
uint64_t hash4(uint64_t a, uint64_t b, int64_t c, int64_t d) {
  return splitmix(splitmix(splitmix(a ^ splitmix(b)) ^ static_cast<uint64_t>(c)) ^ static_cast<uint64_t>(d));
}

// Blocky value noise: per octave a random colour for each cell, octaves summed with falling
// weights; each octave's grid is turned by its own angle so that cell edges meet at corners
// of many shapes and at every scale (an axis-aligned grid would make every corner look alike
// to a correlation window).
Eigen::Vector3d texture(const Surface& s, double u, double v) {
  static constexpr double kWeights[4] = {0.4, 0.3, 0.2, 0.1};
  static constexpr double kAngles[4] = {0.0, 0.61, 1.17, 2.03};  // radians
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  double cell = 0.4;
  for (int k = 0; k < 4; ++k, cell *= 0.5) {
    const double a = kAngles[k] + 0.1 * (s.texture_seed % 7);
    const double ru = std::cos(a) * u + std::sin(a) * v, rv = -std::sin(a) * u + std::cos(a) * v;
    const uint64_t h = hash4(s.texture_seed, k, static_cast<int64_t>(std::floor(ru / cell)),
                             static_cast<int64_t>(std::floor(rv / cell)));
    const double grey = (h & 0xFF) / 255.0;
    const Eigen::Vector3d tint(((h >> 8) & 0xFF) / 255.0, ((h >> 16) & 0xFF) / 255.0, ((h >> 24) & 0xFF) / 255.0);
    c += kWeights[k] * (0.7 * grey * Eigen::Vector3d::Ones() + 0.3 * tint);
  }
  return s.brightness * c;
}

Surface plane_surface(const Eigen::Vector3d& n, double d, uint64_t seed) {
  Surface s;
  s.origin = n * d;
  const Eigen::Vector3d helper = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  s.e1 = helper.cross(n).normalized();
  s.e2 = n.cross(s.e1);
  s.texture_seed = seed;
  return s;
}

View view1(const SceneTruth& t) { return View{t.cam1, t.focal1_px / t.cam1.scale, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero()}; }
View view2(const SceneTruth& t) {
  return View{t.cam2, t.focal2_px / t.cam2.scale, t.R.transpose(), -t.R.transpose() * t.t};
}

double gaussian_from_hash(uint64_t h) {
  const double u1 = ((h >> 11) + 1) * 0x1.0p-53, u2 = (splitmix(h) >> 11) * 0x1.0p-53;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

}  // namespace

std::optional<Eigen::Vector3d> View::ray(const Eigen::Vector2d& px) const {
  const auto p = undistort(cam.normalize(px), cam.lambda);
  if (!p) return std::nullopt;
  return to_world * Eigen::Vector3d(p->x() / focal_n, p->y() / focal_n, 1.0);
}

std::optional<Eigen::Vector2d> View::project(const Eigen::Vector3d& X) const {
  const Eigen::Vector3d c = to_world.transpose() * (X - centre);
  if (c.z() <= 1e-9) return std::nullopt;
  const auto xn = distort(Eigen::Vector2d(focal_n * c.x() / c.z(), focal_n * c.y() / c.z()), cam.lambda);
  if (!xn) return std::nullopt;
  return cam.denormalize(*xn);
}

cv::Mat render_view(const View& v, const std::vector<Surface>& surfaces, const RenderOptions& o, uint64_t noise_seed) {
  const int S = std::max(1, o.supersample);
  cv::Mat img(v.cam.height, v.cam.width, CV_8UC3);
  const Eigen::Vector3d sky(0.25, 0.25, 0.25);
  cv::parallel_for_(cv::Range(0, img.rows), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      auto* out = img.ptr<cv::Vec3b>(y);
      for (int x = 0; x < img.cols; ++x) {
        Eigen::Vector3d acc = Eigen::Vector3d::Zero();
        for (int sy = 0; sy < S; ++sy)
          for (int sx = 0; sx < S; ++sx) {
            const Eigen::Vector2d px(x + (sx + 0.5) / S - 0.5, y + (sy + 0.5) / S - 0.5);
            const auto dir = v.ray(px);
            if (!dir) continue;  // outside the model's domain: black
            const auto hit = cast_ray(surfaces, v.centre, *dir);
            if (!hit) {
              acc += sky;
              continue;
            }
            const Surface& s = surfaces[hit->surface];
            const Eigen::Vector3d q = v.centre + hit->t * *dir - s.origin;
            acc += texture(s, q.dot(s.e1), q.dot(s.e2));
          }
        acc *= 255.0 / (S * S);
        for (int c = 0; c < 3; ++c) {
          const double n = o.noise_grey > 0 ? o.noise_grey * gaussian_from_hash(hash4(noise_seed, c, x, y)) : 0.0;
          // Colour channel order: OpenCV's BGR; acc holds (r, g, b).
          out[x][2 - c] = cv::saturate_cast<uchar>(acc[c] + n);
        }
      }
    }
  });
  return img;
}

namespace {

// Three boxes (half sizes 0.3–0.55, turned 10–35°) with centres at depths z_lo–z_hi.
void add_boxes(Rng& rng, double z_lo, double z_hi, std::vector<Surface>& s) {
  for (int b = 0; b < 3; ++b) {
    const Eigen::Vector3d c(rng.uniform(-0.9, 0.9), rng.uniform(-0.6, 0.6), rng.uniform(z_lo, z_hi));
    const Eigen::Vector3d h(rng.uniform(0.3, 0.55), rng.uniform(0.3, 0.55), rng.uniform(0.3, 0.55));
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(rng.uniform(10.0, 35.0) * std::numbers::pi / 180.0, rng.unit_vector()).toRotationMatrix();
    const uint64_t seed = rng.index(1ull << 62);
    for (int a = 0; a < 3; ++a)
      for (int sign : {-1, 1}) {
        const int i = (a + 1) % 3, j = (a + 2) % 3;
        Surface f;
        f.origin = c + sign * h[a] * R.col(a);
        f.e1 = R.col(i);
        f.e2 = R.col(j);
        f.half_u = h[i];
        f.half_v = h[j];
        f.texture_seed = seed + 2 * a + (sign > 0);
        f.brightness = 0.75 + 0.05 * (2 * a + (sign > 0));  // faces of a box shade differently
        s.push_back(f);
      }
  }
}

}  // namespace

std::vector<Surface> scene_surfaces(const SceneTruth& truth) {
  Rng rng(splitmix(truth.params.seed ^ 0x7265'6E64'6572ull));  // "render"
  std::vector<Surface> s;
  switch (truth.params.scene) {
    case SceneType::Plane: {
      const Eigen::Vector4d& p = *truth.plane;
      s.push_back(plane_surface(p.head<3>(), p[3], rng.index(1ull << 62)));
      break;
    }
    case SceneType::PlaneParallax: {
      // The plane, with three boxes in front of it (and through it): the share of the plane
      // in the rendered matches is what the boxes leave of it, not plane_fraction.
      const Eigen::Vector4d& p = *truth.plane;
      s.push_back(plane_surface(p.head<3>(), p[3], rng.index(1ull << 62)));
      add_boxes(rng, 3.6, 4.4, s);
      break;
    }
    case SceneType::Rotation:
      s.push_back(plane_surface(Eigen::Vector3d(0, 0, 1), 8.0, rng.index(1ull << 62)));
      break;
    case SceneType::General: {
      // A room seen from inside (back wall, floor, ceiling, side walls: a convex box, so the
      // first plane a ray meets is the wall it sees), with three boxes standing in it.
      const double walls[5][4] = {{0, 0, 1, 6.5}, {0, 1, 0, 1.6}, {0, -1, 0, 1.6}, {1, 0, 0, 2.2}, {-1, 0, 0, 2.2}};
      for (int w = 0; w < 5; ++w) {
        s.push_back(plane_surface(Eigen::Vector3d(walls[w][0], walls[w][1], walls[w][2]), walls[w][3],
                                  rng.index(1ull << 62)));
        s.back().brightness = 0.8 + 0.05 * w;
      }
      add_boxes(rng, 3.6, 5.0, s);
      break;
    }
    case SceneType::Static:
      // The depths of the static scene's points (3.5–6.5, synth.h's max_motion_px): a back
      // wall at 6.5 that every ray meets, and three boxes whose centres at 4.6–5.4 keep each
      // corner (at most 0.55·√3 < 0.96 from the centre) between 3.6 and 6.4.
      s.push_back(plane_surface(Eigen::Vector3d(0, 0, 1), 6.5, rng.index(1ull << 62)));
      s.back().brightness = 0.8;
      add_boxes(rng, 4.6, 5.4, s);
      break;
  }
  return s;
}

std::optional<Hit> cast_ray(const std::vector<Surface>& surfaces, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  std::optional<Hit> best;
  for (size_t k = 0; k < surfaces.size(); ++k) {
    const Surface& s = surfaces[k];
    const Eigen::Vector3d n = s.normal();
    const double denom = n.dot(d);
    if (std::abs(denom) < 1e-12) continue;
    const double t = n.dot(s.origin - o) / denom;
    if (!(t > 1e-9) || (best && t >= best->t)) continue;
    if (s.half_u > 0.0) {
      const Eigen::Vector3d q = o + t * d - s.origin;
      if (std::abs(q.dot(s.e1)) > s.half_u || std::abs(q.dot(s.e2)) > s.half_v) continue;
    }
    best = Hit{static_cast<int>(k), t};
  }
  return best;
}

RenderedScene render_scene(const SceneTruth& truth, const RenderOptions& o) {
  RenderedScene r;
  r.surfaces = scene_surfaces(truth);
  const View v1 = view1(truth), v2 = view2(truth);
  const SceneParams& p = truth.params;
  r.image1 = render_view(v1, r.surfaces, o, splitmix(p.seed + 1));
  r.image2 = render_view(v2, r.surfaces, o, splitmix(p.seed + 2));

  // True correspondences: a point of image 1, its surface point, seen unoccluded in image 2.
  Rng rng(splitmix(p.seed ^ 0x6D61'7463'6865ull));  // "matche"
  const int n_out = static_cast<int>(std::lround(p.outlier_fraction * p.n));
  const int n_in = p.n - n_out;
  const long max_attempts = 1000L * (n_in + 10);
  long attempts = 0;
  const Eigen::Vector2d max1(p.width1 - 1.0, p.height1 - 1.0), max2(p.width2 - 1.0, p.height2 - 1.0);
  while (static_cast<int>(r.matches.size()) < n_in) {
    if (++attempts > max_attempts) throw std::runtime_error("synth: the two rendered views overlap too little");
    const Eigen::Vector2d x1(rng.uniform(0.0, max1.x()), rng.uniform(0.0, max1.y()));
    const auto d1 = v1.ray(x1);
    if (!d1) continue;
    const auto h1 = cast_ray(r.surfaces, v1.centre, *d1);
    if (!h1) continue;
    const Eigen::Vector3d X = h1->t * *d1;
    const Eigen::Vector3d X2 = truth.R * X + truth.t;
    if (X2.z() <= 1e-6) continue;
    const auto x2n = distort(Eigen::Vector2d(v2.focal_n * X2.x() / X2.z(), v2.focal_n * X2.y() / X2.z()), p.lambda2);
    if (!x2n) continue;
    const Eigen::Vector2d x2 = truth.cam2.denormalize(*x2n);
    if (x2.x() < 0.0 || x2.y() < 0.0 || x2.x() > max2.x() || x2.y() > max2.y()) continue;
    const auto h2 = cast_ray(r.surfaces, v2.centre, X - v2.centre);  // X at t = 1 unless occluded
    if (!h2 || h2->surface != h1->surface || std::abs(h2->t - 1.0) > 1e-6) continue;
    Correspondence c{x1, x2, true};
    if (p.noise_px > 0.0) {
      c.x1 = (c.x1 + p.noise_px * Eigen::Vector2d(rng.normal(), rng.normal())).cwiseMax(0.0).cwiseMin(max1);
      c.x2 = (c.x2 + p.noise_px * Eigen::Vector2d(rng.normal(), rng.normal())).cwiseMax(0.0).cwiseMin(max2);
    }
    r.matches.push_back(c);
  }
  for (int i = 0; i < n_out; ++i) {
    Correspondence c;
    c.x1 = Eigen::Vector2d(rng.uniform(0.0, max1.x()), rng.uniform(0.0, max1.y()));
    c.x2 = Eigen::Vector2d(rng.uniform(0.0, max2.x()), rng.uniform(0.0, max2.y()));
    c.inlier = false;
    r.matches.push_back(c);
  }
  for (size_t i = r.matches.size(); i > 1; --i) std::swap(r.matches[i - 1], r.matches[rng.index(i)]);
  return r;
}

void write_rendered_scene(const std::string& dir, const Scene& scene, const RenderedScene& rendered,
                          const std::string& ext, int jpeg_quality) {
  Scene with_rendered = scene;
  with_rendered.matches = rendered.matches;
  write_scene(dir, with_rendered);
  std::vector<int> params;
  if (ext == "jpg" || ext == "jpeg") params = {cv::IMWRITE_JPEG_QUALITY, jpeg_quality};
  for (int k = 0; k < 2; ++k) {
    std::vector<uchar> buf;
    if (!imaging::encode_bytes("." + ext, k == 0 ? rendered.image1 : rendered.image2, &buf, params))
      throw std::runtime_error("synth: cannot encode a ." + ext + " image");
    write_file_atomically(dir + "/image" + std::to_string(k + 1) + "." + ext, std::string(buf.begin(), buf.end()));
  }
}

}  // namespace radmatch::synth
