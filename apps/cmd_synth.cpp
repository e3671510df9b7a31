// `radmatch synth`: a synthetic scene with ground truth (data-synth/).
#include <filesystem>
#include <iostream>

#include "cli_common.h"
#include "data-synth/synth.h"
#include "io/errors.h"

namespace radmatch::cli {

void add_synth_command(CLI::App& app, Action& run) {
  auto* cmd = app.add_subcommand("synth", "Write a synthetic scene with ground truth (matches.txt, truth.json)");
  struct Options {
    std::string scene = "general", size1 = "1000x1000", size2 = "1000x1000", out;
    synth::SceneParams params;
  };
  auto opt = std::make_shared<Options>();
  cmd->add_option("--scene", opt->scene, "general | plane | rotation")
      ->check(CLI::IsMember({"general", "plane", "rotation"}))
      ->capture_default_str();
  cmd->add_option("--size1", opt->size1, "Image 1 size")->check(size_validator())->capture_default_str();
  cmd->add_option("--size2", opt->size2, "Image 2 size")->check(size_validator())->capture_default_str();
  cmd->add_option("--lambda1", opt->params.lambda1, "Division-model λ of image 1, normalised units")->capture_default_str();
  cmd->add_option("--lambda2", opt->params.lambda2, "Division-model λ of image 2, normalised units")->capture_default_str();
  cmd->add_option("--noise", opt->params.noise_px, "Gaussian noise σ in pixels")->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd->add_option("--outliers", opt->params.outlier_fraction, "Outlier fraction in [0, 1]")->check(CLI::Range(0.0, 1.0))->capture_default_str();
  cmd->add_option("--n", opt->params.n, "Number of correspondences")->check(CLI::Range(1, 10000000))->capture_default_str();
  cmd->add_option("--seed", opt->params.seed, "Random seed")->capture_default_str();
  cmd->add_option("--out", opt->out, "Output folder (created if missing)")->required();
  run = [opt]() -> int {
    synth::SceneParams p = opt->params;
    p.scene = *synth::parse_scene(opt->scene);
    parse_size(opt->size1, p.width1, p.height1);
    parse_size(opt->size2, p.width2, p.height2);
    const synth::Scene scene = synth::generate(p);
    std::error_code ec;
    std::filesystem::create_directories(opt->out, ec);
    if (ec) throw IoError(opt->out + ": cannot create folder: " + ec.message());
    synth::write_scene(opt->out, scene);
    int inliers = 0;
    for (const auto& c : scene.matches) inliers += c.inlier;
    std::cout << "synth: " << synth::scene_name(p.scene) << " scene, " << scene.matches.size()
              << " correspondences (" << inliers << " inliers) -> " << opt->out << "/matches.txt, "
              << opt->out << "/truth.json\n";
    return kOk;
  };
  cmd->callback([] {});
}

}  // namespace radmatch::cli
