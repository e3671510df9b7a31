// The start of calibrate's bundle adjustment (refine/bundle_adjustment.h): poses and points of a
// window of views from their tracks, for an assumed λ0 and focal length f0. The tracks'
// points are undistorted with λ0 and turned into rays with f0; the first view and the view that
// moves most from it within the first few give the essential matrix and the first points
// (OpenCV's five-point RANSAC and cheirality test); every other view is placed by PnP (RANSAC,
// then Levenberg–Marquardt) on the points seen so far, and each newly placed view triangulates the
// tracks it completes; each time the placed views grow by half, all are adjusted together
// (`adjust`'s bounds and loss, λ and f free) and the rays recomputed with the adjusted λ and f.
// A view that cannot be placed is left out.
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
  bool rotation_only = false;  // initial_rotations: cameras at the origin, points directions
};

// The observations of points seen at least twice, in views with at least 8 of them (repeated
// until stable): a point seen once, or a view held by a handful of points, leaves the joint
// covariance rank-deficient.
std::vector<BundleObservation> well_constrained(std::vector<BundleObservation> obs, size_t n_points, size_t n_views);

// Every observation of a triangulated track in a placed view that `state` reprojects within
// max_px, of points whose rays meet at 0.5° or more (any direction of a rotation-only start);
// well constrained.
std::vector<BundleObservation> observations_within(const std::vector<Track>& tracks, const InitialReconstruction& rec,
                                                   const BundleState& state, const ImageFrame& frame, double max_px);

// Views are 0 … n_views − 1 (the tracks' view numbers). Fails (none, with `failure` set) when no
// two views give a relative pose, or fewer than three views can be placed.
std::optional<InitialReconstruction> initial_reconstruction(const std::vector<Track>& tracks, int n_views,
                                                            const ImageFrame& frame, double lambda0, double focal0,
                                                            const BundleOptions& adjust, std::string* failure);

// The same for a camera that only turns: each view's rotation from the rays it shares with the
// nearest placed view before it (the orthogonal Procrustes fit, twice, the second time without
// the pairs more than three times the median angle off), every track a direction. The start of
// the adjustment with BundleOptions::rotation_only.
std::optional<InitialReconstruction> initial_rotations(const std::vector<Track>& tracks, int n_views,
                                                       const ImageFrame& frame, double lambda0, double focal0,
                                                       std::string* failure);

}  // namespace radmatch
