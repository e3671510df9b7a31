#include "data-synth/collection.h"

#include <opencv2/imgcodecs.hpp>  // IMWRITE_* constants only

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "data-synth/rng.h"
#include "imaging/codecs.h"
#include "io/atomic_file.h"

namespace radmatch::synth {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kLoopMidZ = 1.9;  // the walking area's middle: boxes at z ≥ 2.65 and mirrored ≤ 1.15

// The room of scene_surfaces' general scene (back wall, floor, ceiling, side walls, three
// boxes), closed by a front wall at z = −2, and the three boxes mirrored in z about the walking
// area's middle with their own textures.
std::vector<Surface> room(uint64_t seed) {
  SceneTruth t;
  t.params.scene = SceneType::General;
  t.params.seed = seed;
  std::vector<Surface> s = scene_surfaces(t);
  Surface front;
  front.origin = Eigen::Vector3d(0, 0, -2.0);
  front.texture_seed = seed * 0x9E3779B97F4A7C15ull + 11;
  front.brightness = 0.9;
  s.push_back(front);
  const size_t n = s.size();
  for (size_t k = 0; k < n; ++k) {
    if (s[k].half_u <= 0.0) continue;  // a wall
    Surface m = s[k];
    m.origin.z() = 2 * kLoopMidZ - m.origin.z();
    m.e1.z() = -m.e1.z();
    m.e2.z() = -m.e2.z();
    m.texture_seed ^= 0x5A5A'5A5A'5A5Aull;
    s.push_back(m);
  }
  return s;
}

Eigen::Matrix3d rotation(double heading, double pitch, double roll) {
  return (Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

// The surface points of a grid of view v's pixels, and which surface each is on.
struct ViewSamples {
  std::vector<Eigen::Vector3d> points;
  std::vector<int> surfaces;
};

ViewSamples samples_of(const Collection& c, const CollectionView& v) {
  const int w = c.params.width, h = c.params.height;
  const double step = static_cast<double>(std::max(w, h)) / std::max(1, c.params.grid);
  ViewSamples s;
  for (double y = step / 2 - 0.5; y < h - 0.5; y += step)
    for (double x = step / 2 - 0.5; x < w - 0.5; x += step) {
      const auto d = v.view.ray(Eigen::Vector2d(x, y));
      if (!d) continue;
      const auto hit = cast_ray(c.scenes[v.scene], v.view.centre, *d);
      if (!hit) continue;
      s.points.push_back(v.view.centre + hit->t * *d);
      s.surfaces.push_back(hit->surface);
    }
  return s;
}

// The share of `a`'s samples that view b sees: inside its image, and the first surface on b's
// ray to the point is the point's own (at the point).
double share_seen(const Collection& c, const ViewSamples& a, const CollectionView& b) {
  if (a.points.empty()) return 0.0;
  const std::vector<Surface>& surfaces = c.scenes[b.scene];
  int seen = 0;
  for (size_t k = 0; k < a.points.size(); ++k) {
    const auto px = b.view.project(a.points[k]);
    if (!px || px->x() < -0.5 || px->y() < -0.5 || px->x() > c.params.width - 0.5 || px->y() > c.params.height - 0.5)
      continue;
    const auto hit = cast_ray(surfaces, b.view.centre, a.points[k] - b.view.centre);
    seen += hit && hit->surface == a.surfaces[k] && std::abs(hit->t - 1.0) < 1e-6;
  }
  return static_cast<double>(seen) / a.points.size();
}

}  // namespace

Collection make_collection(const CollectionParams& p) {
  if (p.views < 2) throw std::invalid_argument("collection: needs at least two views");
  if (p.scenes < 0 || p.scenes > p.views) throw std::invalid_argument("collection: scenes must be in [1, views]");
  if (p.width < 32 || p.height < 32) throw std::invalid_argument("collection: images of at least 32x32");
  if (!(p.hfov_deg > 10.0 && p.hfov_deg < 150.0)) throw std::invalid_argument("collection: hfov must be in (10, 150)");
  if (p.grid < 2) throw std::invalid_argument("collection: grid must be at least 2");
  Collection c;
  c.params = p;
  const int scenes = p.scenes > 0 ? p.scenes : (p.views + 49) / 50;
  c.params.scenes = scenes;
  const DivisionCamera cam = DivisionCamera::for_image(p.width, p.height, p.lambda);
  c.focal_px = 0.5 * p.width / std::tan(0.5 * p.hfov_deg * kDeg);
  Rng rng(p.seed);
  for (int s = 0; s < scenes; ++s) {
    c.scenes.push_back(room(p.seed * 1000003ull + static_cast<uint64_t>(s)));
    const int n = p.views / scenes + (s < p.views % scenes);
    for (int i = 0; i < n; ++i) {
      const double theta = 2.0 * std::numbers::pi * (i + rng.uniform(-0.3, 0.3)) / n;
      CollectionView v;
      char name[64];
      std::snprintf(name, sizeof name, "s%02d_v%03d", s, i);
      v.name = name;
      v.scene = s;
      v.index = i;
      v.view.cam = cam;
      v.view.focal_n = c.focal_px / cam.scale;
      v.view.centre = Eigen::Vector3d(1.2 * std::cos(theta), 0.3 * std::sin(2 * theta), kLoopMidZ + 0.45 * std::sin(theta)) +
                      0.05 * Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal());
      v.view.to_world = rotation(theta + 6.0 * kDeg * rng.normal(), (8.0 * std::sin(3 * theta) + 4.0 * rng.normal()) * kDeg,
                                 3.0 * kDeg * rng.normal());
      c.views.push_back(v);
    }
  }
  return c;
}

std::vector<ViewOverlap> collection_overlaps(const Collection& c) {
  const int n = static_cast<int>(c.views.size());
  std::vector<ViewSamples> samples(n);
  cv::parallel_for_(cv::Range(0, n), [&](const cv::Range& r) {
    for (int v = r.start; v < r.end; ++v) samples[v] = samples_of(c, c.views[v]);
  });
  // shares[a][b]: a's share seen by b (views of one scene only).
  std::vector<std::vector<double>> shares(n, std::vector<double>(n, 0.0));
  cv::parallel_for_(cv::Range(0, n), [&](const cv::Range& r) {
    for (int a = r.start; a < r.end; ++a)
      for (int b = 0; b < n; ++b)
        if (b != a && c.views[a].scene == c.views[b].scene) shares[a][b] = share_seen(c, samples[a], c.views[b]);
  });
  std::vector<ViewOverlap> out;
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b)
      if (shares[a][b] > 0.0 || shares[b][a] > 0.0) out.push_back(ViewOverlap{a, b, shares[a][b], shares[b][a]});
  return out;
}

void write_collection(const std::string& dir, const Collection& c, const RenderOptions& o, const std::string& ext,
                      int jpeg_quality) {
  std::vector<int> params;
  if (ext == "jpg" || ext == "jpeg") params = {cv::IMWRITE_JPEG_QUALITY, jpeg_quality};
  nlohmann::json views = nlohmann::json::array();
  for (size_t k = 0; k < c.views.size(); ++k) {
    const CollectionView& v = c.views[k];
    const cv::Mat img = render_view(v.view, c.scenes[v.scene], o, c.params.seed * 7919ull + k + 1);
    std::vector<uchar> buf;
    const std::string file = v.name + "." + ext;
    if (!imaging::encode_bytes("." + ext, img, &buf, params)) throw std::runtime_error("synth: cannot encode a ." + ext + " image");
    write_file_atomically(dir + "/" + file, std::string(buf.begin(), buf.end()));
    const Eigen::Matrix3d R = v.view.to_world.transpose();  // scene → camera
    views.push_back({{"image", file},
                     {"scene", v.scene},
                     {"index", v.index},
                     {"centre", {v.view.centre.x(), v.view.centre.y(), v.view.centre.z()}},
                     {"R", {{R(0, 0), R(0, 1), R(0, 2)}, {R(1, 0), R(1, 1), R(1, 2)}, {R(2, 0), R(2, 1), R(2, 2)}}}});
  }
  nlohmann::json pairs = nlohmann::json::array();
  for (const ViewOverlap& p : collection_overlaps(c))
    pairs.push_back({{"images", {views[p.a]["image"], views[p.b]["image"]}},
                     {"overlap", p.overlap()},
                     {"shared", {p.ab, p.ba}}});
  const DivisionCamera& cam = c.views.front().view.cam;
  nlohmann::json j;
  j["camera"] = {{"width", cam.width},   {"height", cam.height},         {"center", {cam.center.x(), cam.center.y()}},
                 {"scale", cam.scale},   {"lambda", cam.lambda},         {"lambda_px", cam.lambda_px()},
                 {"focal_px", c.focal_px}, {"hfov_deg", c.params.hfov_deg}};
  j["scenes"] = c.params.scenes;
  j["seed"] = c.params.seed;
  j["overlap_grid"] = c.params.grid;
  j["views"] = views;
  j["pairs"] = pairs;
  write_file_atomically(dir + "/truth.json", j.dump(1) + "\n");
}

}  // namespace radmatch::synth
