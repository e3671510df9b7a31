// The start of calibrate's bundle adjustment (refine/bundle_adjustment.h): poses and points of a
// window of views from their tracks, for an assumed λ0 and focal length f0. The tracks'
// points are undistorted with λ0 and turned into rays with f0; the first view and the view that
// moves most from it within the first few give the essential matrix and the first points
// (OpenCV's five-point RANSAC and cheirality test); every other view is placed by PnP (RANSAC,
// then Levenberg–Marquardt) on the points seen so far, and each newly placed view triangulates the
// tracks it completes. A view that cannot be placed is left out.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "geometry/image_frame.h"
#include "pipeline/tracks.h"
#include "refine/bundle_adjustment.h"

namespace radmatch {

struct InitialReconstruction {
  BundleState state;                           // poses of all views (unplaced ones unused), points of all tracks
  std::vector<BundleObservation> observations;  // of placed views and triangulated points only
  std::vector<bool> placed;                    // per view
  std::vector<bool> triangulated;              // per track
  int fixed_view = 0, scale_view = 1;
};

// Views are 0 … n_views − 1 (the tracks' view numbers). Fails (none, with `failure` set) when no
// two views give a relative pose, or fewer than three views can be placed.
std::optional<InitialReconstruction> initial_reconstruction(const std::vector<Track>& tracks, int n_views,
                                                            const ImageFrame& frame, double lambda0, double focal0,
                                                            std::string* failure);

}  // namespace radmatch
