// DEGENSAC (Chum, Werner, Matas, CVPR 2005, "Two-view geometry estimation unaffected by a
// dominant plane"), with the division model: a 7-point F sample with five or more points on one
// plane gives an F that every point of that plane supports whatever the two other points are,
// so on a scene with a dominant plane RANSAC settles on an F with the plane's inliers and a
// wrong epipole. The test finds such samples; the completion replaces their F by plane and
// parallax: F = [e′]× H with e′ fixed by two correspondences off the plane.
//
// All in radmatch's conventions: normalised distorted points x_n, lifted with the model's λ's
// to p = (x_n, y_n, 1 + λ|x_n|²) on which F (p2ᵀ F p1 = 0) and H (p2 ~ H p1) act; consistency
// with H is the RMS of the two transfer errors through the distortion, in distorted pixels
// (h_transfer_distance2, geometry/pixel_error.h; the H family's own test is the geometric
// error, which here moved F on clean booksh from 1.28 to 5.44 px), with F the F family's.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <random>
#include <span>
#include <vector>

#include "geometry/two_view_data.h"
#include "geometry/two_view_model.h"

namespace radmatch {

// The homography compatible with F induced by the plane of three correspondences (Hartley &
// Zisserman §13.2.2, result 13.6): H = A − e′(M⁻¹b)ᵀ, A = [e′]× F, e′ the left null vector of F
// (Fᵀe′ = 0), M the 3×3 matrix of rows p1_iᵀ, b_i = (p2_i × A p1_i)ᵀ(p2_i × e′) / |p2_i × e′|².
// The points are homogeneous (any scale); H has unit Frobenius norm. nullopt when M is
// singular (p1's collinear), a p2 is at the epipole, or the result is not finite.
std::optional<Eigen::Matrix3d> homography_from_fundamental(const Eigen::Matrix3d& F,
                                                           const std::array<Eigen::Vector3d, 3>& p1,
                                                           const std::array<Eigen::Vector3d, 3>& p2);

// The triplets of a 7-point sample DEGENSAC tries (the paper's {1,2,3}, {4,5,6}, {1,2,7},
// {4,5,7}, {3,6,7}, 0-based here): if five of the seven points lie on one plane, one of these
// triplets lies on it.
inline constexpr std::array<std::array<int, 3>, 5> kDegensacTriplets = {
    {{0, 1, 2}, {3, 4, 5}, {0, 1, 6}, {3, 4, 6}, {2, 5, 6}}};

struct SamplePlane {
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();  // on the lifted points, unit Frobenius norm
  Eigen::Matrix3d H_inverse = Eigen::Matrix3d::Identity();
  int consistent = 0;  // sample points within the threshold (≥ 5)
  int triplet = -1;    // index in kDegensacTriplets
};

// DEGENSAC's test of a 7-point sample (x1, x2: its normalised distorted points) against the F
// it gave (with that F's λ's): for each triplet the H of homography_from_fundamental, and the
// sample points whose H distance (h_transfer_distance2's root, distorted pixels with scales s1, s2)
// is below threshold_px. The sample is H-degenerate when some H has ≥ 5 of the 7; that H (the
// one with the most, the first triplet on ties) is returned, nullopt otherwise.
std::optional<SamplePlane> find_sample_plane(const TwoViewModel& f, std::span<const Eigen::Vector2d> x1,
                                             std::span<const Eigen::Vector2d> x2, double s1, double s2,
                                             double threshold_px);

// Plane and parallax: F = [e′]× H, e′ the intersection of the lines (H a1) × a2 and
// (H b1) × b2 through two correspondences a, b off the plane (lifted points). Unit Frobenius
// norm; nullopt when the lines coincide or a point is on the plane (no parallax).
std::optional<Eigen::Matrix3d> fundamental_from_plane_parallax(const Eigen::Matrix3d& H, const Eigen::Vector3d& a1,
                                                               const Eigen::Vector3d& a2, const Eigen::Vector3d& b1,
                                                               const Eigen::Vector3d& b2);

struct ParallaxOptions {
  double h_threshold_px = 3.0;  // a correspondence is off the plane above this H distance
  double f_threshold_px = 2.0;  // and supports a completed F below this F distance
  // Pairs of off-plane correspondences drawn at most, and the confidence of the adaptive stop
  // (Chum et al.'s: until sure, at this confidence, that a pair of off-plane inliers was drawn,
  // with the best F's support among the off-plane points as their inlier ratio).
  int max_pairs = 500;
  double confidence = 0.99;
  // Rounds of refitting H (least squares on the lifted points) to the correspondences within
  // h_threshold_px of it before the candidates are taken; 0: the given H.
  int refits = 2;
};

// Completes an H-degenerate sample: H refitted to its inliers (`refits`), the correspondences of
// `data` off that plane (H distance at least h_threshold_px, under λ1, λ2) are the parallax
// candidates; pairs of them are drawn
// with `rng` and each gives F = [e′]× H (fundamental_from_plane_parallax), scored by the number
// of candidates within f_threshold_px of it (the plane's points support every such F alike).
// Returns the best F with λ1, λ2, or nullopt when fewer than two candidates or no pair gives
// an F. `scratch` holds the candidates (no allocation once grown).
std::optional<TwoViewModel> complete_by_parallax(const Eigen::Matrix3d& H, const Eigen::Matrix3d& H_inverse,
                                                 double lambda1, double lambda2, const TwoViewData& data,
                                                 const ParallaxOptions& options, std::mt19937_64& rng,
                                                 std::vector<int>* scratch);

}  // namespace radmatch
