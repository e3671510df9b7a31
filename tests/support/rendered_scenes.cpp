#include "support/rendered_scenes.h"

#include <filesystem>

#include "support/images.h"
#include "support/run.h"

namespace radmatch::testing {

std::string* RenderedScenes::dir_ = nullptr;

void RenderedScenes::SetUpTestSuite() {
  dir_ = new std::string(make_temp_dir());
  render_scene_pair(synth::SceneType::General, 3, path("g1.png"), path("g2.png"));
  render_scene_pair(synth::SceneType::Plane, 2, path("p1.png"), path("p2.png"));
}

void RenderedScenes::TearDownTestSuite() {
  std::filesystem::remove_all(*dir_);
  delete dir_;
  dir_ = nullptr;
}

}  // namespace radmatch::testing
