#include "data-synth/sequence.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <numbers>

#include "data-synth/render.h"
#include "imaging/codecs.h"
#include "io/atomic_file.h"
#include "io/errors.h"

namespace radmatch::synth {

SequenceRenderer::SequenceRenderer(const SequenceParams& p) : params_(p) {
  SceneTruth room;
  room.params.scene = SceneType::General;
  room.params.seed = p.seed;
  surfaces_ = scene_surfaces(room);
}

cv::Mat SequenceRenderer::frame(int k, Eigen::Matrix3d* to_world, Eigen::Vector3d* centre) const {
  const SequenceParams& p = params_;
  RenderOptions options;
  options.supersample = p.supersample;
  options.noise_grey = p.noise_grey;
  View view;
  view.cam = DivisionCamera::for_image(p.width, p.height, p.lambda);
  view.focal_n = p.focal_n;
  if (p.motion == SequenceMotion::Forward || p.motion == SequenceMotion::Walk) {
    // Walk: the forward path's first walk_leg frames, then back along them, and so on.
    int j = k;
    if (p.motion == SequenceMotion::Walk) {
      const int leg = std::max(1, p.walk_leg), phase = k % (2 * leg);
      j = phase < leg ? phase : 2 * leg - phase;
    }
    view.centre = Eigen::Vector3d(0.1 * p.step * j * std::sin(0.3 * j), 0.05 * p.step * j, p.step * j);
  } else if (p.motion == SequenceMotion::Turn) {
    const double a = p.turn_deg * k * std::numbers::pi / 180.0;
    view.to_world = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix();
  }
  if (to_world) *to_world = view.to_world;
  if (centre) *centre = view.centre;
  return render_view(view, surfaces_, options, p.seed * 1000003ull + static_cast<uint64_t>(k));
}

RenderedSequence render_sequence(const SequenceParams& p) {
  const SequenceRenderer renderer(p);
  RenderedSequence out;
  for (int k = 0; k < p.frames; ++k) {
    Eigen::Matrix3d r;
    Eigen::Vector3d c;
    out.frames.push_back(renderer.frame(k, &r, &c));
    out.to_world.push_back(r);
    out.centres.push_back(c);
  }
  return out;
}

void write_sequence(const std::string& dir, const SequenceParams& p, const RenderedSequence& s) {
  std::filesystem::create_directories(dir);
  for (size_t k = 0; k < s.frames.size(); ++k) {
    char name[64];
    std::snprintf(name, sizeof name, "frame_%04zu.png", k);
    std::vector<unsigned char> buf;
    const std::string path = (std::filesystem::path(dir) / name).string();
    if (!imaging::encode_bytes(".png", s.frames[k], &buf)) throw IoError(path + ": cannot encode the image");
    write_file_atomically(path, std::string(buf.begin(), buf.end()));
  }
  const char* motion = p.motion == SequenceMotion::Forward ? "forward"
                       : p.motion == SequenceMotion::Turn  ? "turn"
                       : p.motion == SequenceMotion::Walk  ? "walk"
                                                           : "static";
  std::ostringstream truth;
  truth << "{\"motion\": \"" << motion << "\", \"frames\": " << p.frames << ", \"width\": " << p.width
      << ", \"height\": " << p.height << ", \"lambda\": " << p.lambda
      << ", \"focal_px\": " << p.focal_n * std::max(p.width, p.height) / 2.0 << "}\n";
  write_file_atomically((std::filesystem::path(dir) / "truth.json").string(), truth.str());
}

}  // namespace radmatch::synth
