// TwoViewEstimate::second_motion (estimate_two_view's last stage): when the reported model's λ
// is not determined, an H among the correspondences it does not explain.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "pipeline/two_view_stages.h"

namespace radmatch {
namespace {

// Fewer correspondences left than this, or an H with fewer inliers: no second motion. An H's
// λ is determined only with at least 15 inliers on each side of the centre (lambda_doubt's
// halves), so the search also stops once no H with this many is likely
// (h_min_inliers_of_interest): on the real pairs of bench_estimate_real a full search among
// the leftovers made the estimate 1.5× slower.
constexpr int kMinSecondMotion = 30;
// ... and the H must hold this share of the leftovers: the next motion of a scene (a planar
// object in front of a static background) is most of what the reported model leaves, the rest
// are mismatches. Proving that no H with 30 of some 170 leftovers exists ran the search to its
// iteration cap (7,000 samples at 0.999 confidence): 233 of the 1435 ms of radmatch pair on a
// real whiteboard pair, whose H holds all but one of its inliers on one side of the centre.
constexpr double kSecondMotionShare = 0.25;

}  // namespace

void search_second_motion(const TwoViewData& data, DistortionMode mode, const EstimateOptions& o,
                          const std::vector<int>& order, TwoViewEstimate& rep) {
  const ModelEstimate* reported = rep.reported_model();
  if (!reported || reported->lambda_certainty.determined) return;
  // The reported model's inliers only: F of a static background (no baseline to speak of) also
  // passes through many of the object's points by chance.
  std::vector<char> explained(data.size(), 0);
  for (const int i : reported->inlier_indices) explained[i] = 1;
  std::vector<int> remaining;
  for (int i = 0; i < static_cast<int>(data.size()); ++i)
    if (!explained[i]) remaining.push_back(i);
  if (static_cast<int>(remaining.size()) < kMinSecondMotion) return;
  SecondMotion sm;
  sm.remaining = static_cast<int>(remaining.size());
  EstimateOptions ho = o;
  ho.ransac.h_min_inliers_of_interest =
      std::max({o.ransac.h_min_inliers_of_interest, kMinSecondMotion,
                static_cast<int>(std::ceil(kSecondMotionShare * static_cast<double>(remaining.size())))});
  const FamilyResult h = estimate_family(data, remaining, ModelKind::H, mode, ho, order);
  if (!h.found)
    sm.failure = h.failure;
  else if (static_cast<int>(h.inliers.size()) < kMinSecondMotion)
    sm.failure = "an H with " + std::to_string(h.inliers.size()) + " inliers, fewer than " +
                 std::to_string(kMinSecondMotion);
  else
    sm.model = to_model_estimate(h, ModelKind::H, o, rep.images[0], rep.images[1]);
  rep.second_motion = std::move(sm);
}

}  // namespace radmatch
