// Coarse-to-fine correlation search: the image motion of a pair estimated on a coarse pyramid
// level, to centre the full-resolution correlation windows where each point went.
//
// Each image is reduced by a power of two until its longer side is at most
// CoarseOptions::max_side (area averaging), Harris corners are found there and matched by NCC
// over the whole coarse image (mutual best matches: at that size every corner can be compared
// with every other), and the matches whose displacement their neighbours share (the motion
// consensus filter) become the anchors of a motion field (features/ncc_matcher.h): at full
// resolution each point of image 1 is searched for around where its nearest anchors went
// (NccOptions::motion). A field rather than one homography: a homography fitted to a 3D
// scene follows its dominant plane and sends the rest of the points outside their windows.
// The largest motion this finds is any that leaves CoarseOptions::min_anchors corners of the
// coarse images in common, bounded by the overlap of the views rather than by a window, as long
// as the correlation patches still compare: the in-plane rotation and scale change of a
// similarity fitted to the anchors turn and scale image 2's full-resolution patches
// (patch_warp), and are reported so that a caller can say why correlation was not tried
// beyond what that compensates.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

#include "features/keypoints.h"
#include "features/ncc_matcher.h"

namespace radmatch {

struct CoarseOptions {
  int max_side = 400;        // the coarse level's longer side is at most this (pixels)
  int max_points = 500;      // Harris corners per coarse image
  // The anchors' motion consensus (features/motion_consensus.h) at the coarse level: sparser
  // matches than at full resolution, so a wider neighbourhood, as shares of the longer side.
  double consensus_radius = 0.15, consensus_tolerance = 0.03;
  float threshold = 0.8f;    // NCC acceptance at the coarse level
  int min_anchors = 12;      // fewer consistent coarse matches: no motion found
  double similarity_px = 3.0;  // RANSAC threshold of the similarity, coarse pixels
};

// One image's coarse level: the reduced image, its corners and their correlation patches.
struct CoarseLevel {
  int factor = 1;             // full-resolution pixels per coarse pixel (a power of two)
  int width = 0, height = 0;  // of the full-resolution image
  cv::Mat grey;
  std::vector<Keypoint> kps;
  NccPatches patches;
};
CoarseLevel prepare_coarse(const cv::Mat& grey, const CoarseOptions& options = {});

struct CoarseMotion {
  bool found = false;
  MotionField field;            // anchors in full-resolution pixels
  int factor = 1;               // of image 1's coarse level
  int matches = 0, anchors = 0;  // coarse NCC matches, and those kept as anchors
  // The similarity x2 = s R x1 + t fitted to the anchors (RANSAC): where image 1's centre
  // goes (pixels, image 2 minus image 1), the rotation (degrees, from x towards y, i.e.
  // clockwise on screen) and the scale (image 2 / image 1); its inliers among the anchors.
  double shift_x = 0.0, shift_y = 0.0, rotation_deg = 0.0, scale = 1.0;
  int similarity_inliers = 0;
  // The grid on which image 2's full-resolution patches compare with image 1's unwarped ones
  // (NccPatches::warp): similarity_patch_warp of the similarity; the identity when not found.
  Eigen::Matrix2d patch_warp() const;
};
CoarseMotion estimate_coarse_motion(const CoarseLevel& a, const CoarseLevel& b, const CoarseOptions& options = {});

}  // namespace radmatch
