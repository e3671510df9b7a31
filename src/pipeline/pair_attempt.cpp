// One matcher's attempt at a pair (pair_stages.h): both images' features, the putative
// matches, the consensus filter, the estimate; the estimate's input and an attempt's measures.
#include <algorithm>

#include "pipeline/pair_stages.h"

namespace radmatch {

void estimate_attempt(PairAttempt* at, const LoadedImage& a, const LoadedImage& b, const EstimateOptions& eo) {
  ImageInfo ia = image_info_for(a), ib = image_info_for(b);
  if (eo.centers[0]) ia.center = *eo.centers[0];  // --center1/--center2
  if (eo.centers[1]) ib.center = *eo.centers[1];
  at->estimate = estimate_two_view(estimate_input(*at, ia, ib), eo);
}

std::optional<CoarseMotion> coarse_motion_of(const ImageFeatures& fa, const ImageFeatures& fb, const PairOptions& o) {
  if (!o.coarse_to_fine || o.ncc.motion) return std::nullopt;
  prepare_both(fa, fb, [](const ImageFeatures& f) { f.coarse(); });
  return estimate_coarse_motion(fa.coarse(), fb.coarse(), o.coarse);
}

PairAttempt run_attempt(MatcherKind kind, const ImageFeatures& fa, const ImageFeatures& fb, const PairOptions& o,
                        const EstimateOptions& eo, const std::optional<CoarseMotion>& coarse) {
  PairAttempt at;
  at.matcher = kind;
  const LoadedImage& a = fa.image();
  const LoadedImage& b = fb.image();
  auto prepare = [&](auto&& f) { return prepare_both(fa, fb, f); };
  if (kind == MatcherKind::Ncc) {
    at.detect_ms = prepare([](const ImageFeatures& f) { f.ncc(); });
    const auto t0 = PairClock::now();
    at.k1 = fa.harris();
    at.k2 = fb.harris();
    NccOptions ncc = o.ncc;
    if (coarse && coarse->found) ncc.motion = coarse->field;
    const Eigen::Matrix2d warp = coarse ? coarse->patch_warp() : Eigen::Matrix2d::Identity();
    if (warp.isIdentity(0.0)) {
      at.putative = match_ncc_prepared(fa.ncc(), at.k1, fb.ncc(), at.k2, ncc);
    } else {
      // Image 2 turned or scaled: its patches on the similarity's grid.
      at.putative = match_ncc_prepared(fa.ncc(), at.k1, warp_ncc_patches(fb.ncc(), at.k2, warp), at.k2, ncc);
    }
    at.match_ms = ms_since(t0);
  } else {
    at.detect_ms = prepare([](const ImageFeatures& f) { f.sift(); });
    const auto t0 = PairClock::now();
    at.k1 = fa.sift().kps;
    at.k2 = fb.sift().kps;
    at.putative = match_sift_features(fa.sift(), fb.sift(), o.sift);
    at.match_ms = ms_since(t0);
  }
  at.raw_putative = static_cast<int>(at.putative.size());
  if (o.consensus_filter && kind == MatcherKind::Ncc) {
    const auto t0 = PairClock::now();
    at.putative = filter_by_motion_consensus(at.putative, at.k1, at.k2, a.grey.cols, a.grey.rows, o.consensus);
    at.match_ms += ms_since(t0);
  }
  estimate_attempt(&at, a, b, eo);
  return at;
}

EstimateInput estimate_input(const PairAttempt& at, const ImageInfo& a, const ImageInfo& b) {
  EstimateInput in;
  in.image1 = a;
  in.image2 = b;
  in.x1.reserve(at.putative.size());
  in.x2.reserve(at.putative.size());
  in.scores.reserve(at.putative.size());
  for (const auto& m : at.putative) {
    in.x1.push_back(at.k1[m.i1].px);
    in.x2.push_back(at.k2[m.i2].px + Eigen::Vector2d(m.dx2, m.dy2));
    in.scores.push_back(m.score);  // NCC, or 1 − SIFT's distance ratio: PROSAC's order
  }
  return in;
}

ImageInfo image_info_for(const LoadedImage& image) {
  ImageInfo i;
  static_cast<ImageFrame&>(i) = ImageFrame::for_image(image.grey.cols, image.grey.rows);
  i.path = image.path;
  return i;
}

int PairAttempt::verified() const {
  const ModelEstimate* m = estimate.found ? estimate.reported_model() : nullptr;
  return m ? m->inliers : 0;
}

double PairAttempt::coverage() const {
  const ModelEstimate* m = estimate.found ? estimate.reported_model() : nullptr;
  if (!m || k1.empty() || estimate.images.empty()) return 0.0;
  const ImageInfo& im = estimate.images[0];
  constexpr int kCells = 8;
  auto cell = [&](const Eigen::Vector2d& p) {
    const int cx = std::clamp(static_cast<int>(p.x() * kCells / im.width), 0, kCells - 1);
    const int cy = std::clamp(static_cast<int>(p.y() * kCells / im.height), 0, kCells - 1);
    return cy * kCells + cx;
  };
  std::vector<char> has_kp(kCells * kCells, 0), has_inlier(kCells * kCells, 0);
  for (const auto& k : k1) has_kp[cell(k.px)] = 1;
  for (int i : m->inlier_indices) has_inlier[cell(estimate.matches[i].x1)] = 1;
  int a = 0, b = 0;
  for (int c = 0; c < kCells * kCells; ++c) {
    a += has_inlier[c] && has_kp[c];
    b += has_kp[c];
  }
  return b ? static_cast<double>(a) / b : 0.0;
}

}  // namespace radmatch
