// Correspondences that cannot determine a two-view model, whatever the model: in either image
// they all lie within the inlier threshold of one point, or of one line (a homography or a
// fundamental matrix fitted to them is one of a whole family that fits them as well). Checked on
// the data a family searches and on the inliers of the model it finds (estimate_pipeline.h).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "geometry/two_view_data.h"

namespace radmatch {

// The reason, or nothing when the points spread beyond `threshold_px` across every line in both
// images (or there are none). `what`: how the reason names them ("the 200 correspondences").
std::optional<std::string> degenerate_points(const TwoViewData& data, double threshold_px, const std::string& what);
// The same for the correspondences `indices` of `data` ("its 200 inliers").
std::optional<std::string> degenerate_points(const TwoViewData& data, const std::vector<int>& indices,
                                             double threshold_px, const std::string& what);

}  // namespace radmatch
