// Issue 19's motion measurement: how far the correlation matcher reaches. Rendered general
// scenes (a room with boxes, 640×480, λ −0.3 in both views); camera 2 is camera 1 turned
// about its vertical axis and moved sideways, by amounts that give image motions (at the
// scene's median depth) from 5 to 300 px. Every Harris corner of image 1 whose surface point
// camera 2 sees (unoccluded, inside image 2) and that has a corner of image 2 within 1.5 px
// of where it lands is a true correspondence; the recall of a bin of true motion |x2 − x1| is
// the share of its true correspondences that the matcher's putative matches (after the
// motion-consensus filter, as `radmatch pair` uses them) hold within 1.5 px. With the
// coarse-to-fine search (the default) and without it (each window around the same position,
// ±50 px at this size).
//   usage: ncc_motion_recall [SEEDS=4]
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include <Eigen/Geometry>

#include "data-synth/render.h"
#include "data-synth/synth.h"
#include "features/coarse_motion.h"
#include "features/keypoints.h"
#include "features/motion_consensus.h"
#include "features/ncc_matcher.h"

using namespace radmatch;

namespace {

constexpr double kMedianDepth = 5.0;  // of the rendered room (its back wall and boxes: 3.5–8)
constexpr double kTolerancePx = 1.5;
const double kBinEdges[] = {0, 10, 25, 50, 100, 150, 200, 250, 300, 400};
constexpr int kBins = sizeof kBinEdges / sizeof kBinEdges[0] - 1;

int bin_of(double motion) {
  for (int b = 0; b < kBins; ++b)
    if (motion < kBinEdges[b + 1]) return b;
  return -1;
}

struct Tally {
  int truths[kBins] = {}, found[2][kBins] = {};
};

// Where camera 2 sees the surface point behind pixel x1 of camera 1, if it sees it unoccluded.
std::optional<Eigen::Vector2d> true_position(const synth::View& v1, const synth::View& v2,
                                             const std::vector<synth::Surface>& surfaces, const Eigen::Vector2d& x1) {
  const auto ray = v1.ray(x1);
  if (!ray) return std::nullopt;
  const auto hit = synth::cast_ray(surfaces, v1.centre, *ray);
  if (!hit) return std::nullopt;
  const Eigen::Vector3d X = v1.centre + hit->t * *ray;
  const auto x2 = v2.project(X);
  if (!x2) return std::nullopt;
  const auto back = synth::cast_ray(surfaces, v2.centre, X - v2.centre);  // occluded on the way?
  if (!back || std::abs(back->t - 1.0) > 1e-6) return std::nullopt;
  return x2;
}

}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 4;
  const double motions[] = {5, 10, 25, 50, 100, 150, 200, 250, 300};
  Tally tally;
  std::printf("%4s %6s | %6s %6s | %7s %7s (correct putative matches: coarse-to-fine, plain)\n", "seed", "motion",
              "kp1", "truths", "c2f", "plain");
  for (int seed = 1; seed <= seeds; ++seed) {
    synth::SceneParams p;
    p.scene = synth::SceneType::General;
    p.width1 = p.width2 = 640;
    p.height1 = p.height2 = 480;
    p.lambda1 = p.lambda2 = -0.3;
    p.n = 0;
    p.seed = seed;
    const synth::Scene scene = synth::generate(p);
    const std::vector<synth::Surface> surfaces = synth::scene_surfaces(scene.truth);
    const synth::View v1{scene.truth.cam1, scene.truth.focal1_px / scene.truth.cam1.scale, Eigen::Matrix3d::Identity(),
                         Eigen::Vector3d::Zero()};
    synth::RenderOptions ro;
    ro.supersample = 2;
    cv::Mat grey1;
    cv::cvtColor(synth::render_view(v1, surfaces, ro, 2 * seed), grey1, cv::COLOR_BGR2GRAY);
    const std::vector<Keypoint> k1 = detect_harris(grey1);
    const NccPatches p1 = prepare_ncc(grey1, k1, NccOptions{}.patch_radius);
    const CoarseLevel c1 = prepare_coarse(grey1);
    for (double m : motions) {
      // Half of the motion from turning (yaw), half from moving sideways at the median depth,
      // both moving the image the same way.
      const double f_px = scene.truth.focal1_px;
      const double yaw = std::atan(0.5 * m / f_px);
      synth::View v2 = v1;
      v2.to_world = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()).toRotationMatrix();
      v2.centre = Eigen::Vector3d(0.5 * m / f_px * kMedianDepth, 0.0, 0.0);
      cv::Mat grey2;
      cv::cvtColor(synth::render_view(v2, surfaces, ro, 2 * seed + 1), grey2, cv::COLOR_BGR2GRAY);
      const std::vector<Keypoint> k2 = detect_harris(grey2);
      const NccPatches p2 = prepare_ncc(grey2, k2, NccOptions{}.patch_radius);

      // The true correspondences among the corners, and each one's motion bin.
      std::vector<int> truth_bin(k1.size(), -1);
      std::vector<Eigen::Vector2d> truth_at(k1.size());
      int truths = 0;
      for (size_t i = 0; i < k1.size(); ++i) {
        const auto x2 = true_position(v1, v2, surfaces, k1[i].px);
        if (!x2 || x2->x() < 0 || x2->y() < 0 || x2->x() > grey2.cols - 1 || x2->y() > grey2.rows - 1) continue;
        bool corner = false;
        for (const auto& k : k2) corner = corner || (k.px - *x2).norm() < kTolerancePx;
        if (!corner) continue;
        const int b = bin_of((*x2 - k1[i].px).norm());
        if (b < 0) continue;
        truth_bin[i] = b;
        truth_at[i] = *x2;
        ++tally.truths[b];
        ++truths;
      }
      int correct[2] = {0, 0};
      for (int mode = 0; mode < 2; ++mode) {
        NccOptions o;
        if (mode == 0) {
          const CoarseMotion cm = estimate_coarse_motion(c1, prepare_coarse(grey2));
          if (cm.found) o.motion = cm.field;
        }
        const std::vector<PutativeMatch> raw = match_ncc_prepared(p1, k1, p2, k2, o);
        const std::vector<PutativeMatch> kept = filter_by_motion_consensus(raw, k1, k2, grey1.cols, grey1.rows, {});
        std::vector<char> hit(k1.size(), 0);
        for (const PutativeMatch& q : kept) {
          if (truth_bin[q.i1] < 0 || hit[q.i1]) continue;
          const Eigen::Vector2d x2 = k2[q.i2].px + Eigen::Vector2d(q.dx2, q.dy2);
          if ((x2 - truth_at[q.i1]).norm() < kTolerancePx) {
            hit[q.i1] = 1;
            ++tally.found[mode][truth_bin[q.i1]];
            ++correct[mode];
          }
        }
      }
      std::printf("%4d %6.0f | %6zu %6d | %7d %7d\n", seed, m, k1.size(), truths, correct[0], correct[1]);
      std::fflush(stdout);
    }
  }
  std::printf("\nrecall per bin of true motion (px), correct putative matches / true correspondences:\n");
  std::printf("%-10s %8s %14s %14s\n", "motion", "truths", "coarse-to-fine", "plain window");
  for (int b = 0; b < kBins; ++b) {
    if (tally.truths[b] == 0) continue;
    char name[32];
    std::snprintf(name, sizeof name, "%.0f-%.0f", kBinEdges[b], kBinEdges[b + 1]);
    std::printf("%-10s %8d %13.1f%% %13.1f%%\n", name, tally.truths[b], 100.0 * tally.found[0][b] / tally.truths[b],
                100.0 * tally.found[1][b] / tally.truths[b]);
  }
  return 0;
}
