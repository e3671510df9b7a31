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

RenderedSequence render_sequence(const SequenceParams& p) {
  SceneTruth room;
  room.params.scene = SceneType::General;
  room.params.seed = p.seed;
  const std::vector<Surface> surfaces = scene_surfaces(room);
  RenderOptions options;
  options.supersample = p.supersample;
  options.noise_grey = p.noise_grey;
  RenderedSequence out;
  for (int k = 0; k < p.frames; ++k) {
    View view;
    view.cam = DivisionCamera::for_image(p.width, p.height, p.lambda);
    view.focal_n = p.focal_n;
    if (p.motion == SequenceMotion::Forward) {
      view.centre = Eigen::Vector3d(0.1 * p.step * k * std::sin(0.3 * k), 0.05 * p.step * k, p.step * k);
    } else if (p.motion == SequenceMotion::Turn) {
      const double a = p.turn_deg * k * std::numbers::pi / 180.0;
      view.to_world = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix();
    }
    out.frames.push_back(render_view(view, surfaces, options, p.seed * 1000003ull + static_cast<uint64_t>(k)));
    out.to_world.push_back(view.to_world);
    out.centres.push_back(view.centre);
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
  const char* motion = p.motion == SequenceMotion::Forward ? "forward" : p.motion == SequenceMotion::Turn ? "turn" : "static";
  std::ostringstream truth;
  truth << "{\"motion\": \"" << motion << "\", \"frames\": " << p.frames << ", \"width\": " << p.width
      << ", \"height\": " << p.height << ", \"lambda\": " << p.lambda
      << ", \"focal_px\": " << p.focal_n * std::max(p.width, p.height) / 2.0 << "}\n";
  write_file_atomically((std::filesystem::path(dir) / "truth.json").string(), truth.str());
}

}  // namespace radmatch::synth
