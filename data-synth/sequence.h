// Rendered sequences of one camera (one division-model lens) for `radmatch calibrate`: the room
// of the `general` scene (render.h), seen by a camera that moves forward, turns, or stands still.
// Forward motion puts the epipole near the distortion centre, where two views cannot fix λ
// (distortion moves points along their epipolar lines); many views of the same points can.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "data-synth/render.h"

namespace radmatch::synth {

// Walk: forward and back along the room (legs of walk_leg frames), for clips of any length.
enum class SequenceMotion { Forward, Turn, Static, Walk };

struct SequenceParams {
  SequenceMotion motion = SequenceMotion::Forward;
  int frames = 20;
  int width = 640, height = 480;
  double lambda = -0.3;
  double focal_n = 0.9;      // focal length / s
  double step = 0.05;        // forward: scene units per frame (the room is 4.4 wide, 6.5 deep)
  double turn_deg = 1.0;     // turn: degrees per frame about the vertical axis
  int walk_leg = 60;         // walk: frames per leg (forward, then back the same way)
  double noise_grey = 1.0;
  int supersample = 2;
  uint64_t seed = 1;
};

struct RenderedSequence {
  std::vector<cv::Mat> frames;  // 8-bit BGR
  std::vector<Eigen::Matrix3d> to_world;  // camera → scene rotation, per frame
  std::vector<Eigen::Vector3d> centres;   // camera centres, per frame
};

// Frame k: forward motion along the optical axis with a small sideways and vertical wobble
// (k·step ahead, 0.1·step sideways per frame) so that the epipole stays near the image centre;
// turn: a rotation about the vertical axis through the camera centre (no translation); static:
// the first frame every time (only the noise differs).
RenderedSequence render_sequence(const SequenceParams& params);

// The same one frame at a time (long clips: nothing kept): the scene once, then frame k of it,
// with its camera pose.
class SequenceRenderer {
 public:
  explicit SequenceRenderer(const SequenceParams& params);
  cv::Mat frame(int k, Eigen::Matrix3d* to_world = nullptr, Eigen::Vector3d* centre = nullptr) const;

 private:
  SequenceParams params_;
  std::vector<Surface> surfaces_;
};

// Writes DIR/frame_NNNN.png and DIR/truth.json (the parameters: lambda, focal_px, motion).
void write_sequence(const std::string& dir, const SequenceParams& params, const RenderedSequence& sequence);

}  // namespace radmatch::synth
