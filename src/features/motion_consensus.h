// A cheap filter ahead of RANSAC: a true match moves like its neighbours (the image motion
// of a rigid scene is smooth except across depth edges), a wrong one moves at random. Keeps
// the matches that at least `min_support` other matches within `radius` pixels in image 1
// agree with: displacement x2 − x1 within `tolerance` pixels. Raising the inlier share from
// about a half to most of the matches shortens RANSAC on 9-point samples many times over.
#pragma once

#include <vector>

#include "features/keypoints.h"
#include "features/ncc_matcher.h"

namespace radmatch {

struct ConsensusOptions {
  double radius = 0.0;     // 0: 8 % of the larger side of image 1
  double tolerance = 0.0;  // 0: 2.5 % of the larger side of image 1
  int min_support = 2;
};

std::vector<PutativeMatch> filter_by_motion_consensus(const std::vector<PutativeMatch>& matches,
                                                      const std::vector<Keypoint>& k1, const std::vector<Keypoint>& k2,
                                                      int width1, int height1, const ConsensusOptions& options = {});

}  // namespace radmatch
