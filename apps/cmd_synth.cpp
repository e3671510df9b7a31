// `radmatch synth`: a synthetic scene with ground truth (data-synth/).
#include <filesystem>
#include <tuple>
#include <iostream>

#include "cli_common.h"
#include "imaging/codecs.h"
#include "data-synth/collection.h"
#include "data-synth/render.h"
#include "data-synth/synth.h"
#include "io/errors.h"

namespace radmatch::cli {

namespace {

// synth --collection: render the views and write their overlaps.
template <class Options>
int write_collection_command(const Options& opt) {
  synth::CollectionParams cp = opt.collection;
  cp.seed = opt.params.seed;
  parse_size(opt.collection_size, cp.width, cp.height);
  if (uint64_t(cp.width) * cp.height * opt.supersample * opt.supersample > imaging::max_image_pixels())
    throw InputError("--size: " + opt.collection_size + " at " + std::to_string(opt.supersample) +
                     "x supersampling is more than the limit of " + std::to_string(imaging::max_image_pixels()) +
                     " pixels to render (RADMATCH_MAX_PIXELS raises it)");
  const synth::Collection c = synth::make_collection(cp);
  std::error_code ec;
  std::filesystem::create_directories(opt.out, ec);
  if (ec) throw IoError(opt.out + ": cannot create folder: " + ec.message());
  synth::RenderOptions ro;
  ro.supersample = opt.supersample;
  synth::write_collection(opt.out, c, ro, opt.image_format, opt.jpeg_quality);
  std::cout << "synth: a collection of " << c.views.size() << " views of " << c.params.scenes << " scenes ("
            << cp.width << "x" << cp.height << ") -> " << opt.out << "/s*_v*." << opt.image_format << ", " << opt.out
            << "/truth.json\n";
  return kOk;
}

}  // namespace

void add_synth_command(CLI::App& app, Action& run) {
  auto* cmd = app.add_subcommand("synth", "Write a synthetic scene with ground truth (matches.txt, truth.json)");
  struct Options {
    std::string scene = "general", size1 = "1000x1000", size2 = "1000x1000", out, image_format = "png";
    synth::SceneParams params;
    bool render = false;
    int jpeg_quality = 92, supersample = 3;
    synth::CollectionParams collection{.views = 0};
    std::string collection_size = "320x240";
  };
  auto opt = std::make_shared<Options>();
  std::string scenes;
  for (const std::string& name : synth::scene_names()) {
    if (!scenes.empty()) scenes += " | ";
    scenes += name;
  }
  cmd->add_option("--scene", opt->scene,
                  scenes + " (static: sub-pixel motion; plane_parallax: a dominant plane and --plane-fraction)")
      ->check(CLI::IsMember(synth::scene_names()))
      ->capture_default_str();
  cmd->add_option("--plane-fraction", opt->params.plane_fraction,
                  "plane_parallax: the share of the inliers on the plane, in [0, 1]")
      ->check(finite_range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--zoom", opt->params.zoom,
                  "Camera 2's focal length as a multiple of camera 1's (0: each drawn on its own)")
      ->check(finite_range(0.0, 100.0))
      ->capture_default_str();
  cmd->add_option("--size1", opt->size1, "Image 1 size")->check(size_validator())->capture_default_str();
  cmd->add_option("--size2", opt->size2, "Image 2 size")->check(size_validator())->capture_default_str();
  cmd->add_option("--lambda1", opt->params.lambda1, "Division-model λ of image 1, normalised units")->check(finite_range(-10, 10))->capture_default_str();
  cmd->add_option("--lambda2", opt->params.lambda2, "Division-model λ of image 2, normalised units")->check(finite_range(-10, 10))->capture_default_str();
  cmd->add_option("--noise", opt->params.noise_px, "Gaussian noise σ in pixels")->check(finite_range(0, 1e4))->capture_default_str();
  cmd->add_option("--outliers", opt->params.outlier_fraction, "Outlier fraction in [0, 1]")->check(finite_range(0.0, 1.0))->capture_default_str();
  cmd->add_option("--n", opt->params.n, "Number of correspondences")->check(integer_range(1, 10000000))->capture_default_str();
  cmd->add_option("--seed", opt->params.seed, "Random seed")->check(unsigned_64())->capture_default_str();
  cmd->add_option("--out", opt->out, "Output folder (created if missing)")->required();
  cmd->add_flag("--render", opt->render,
                "Also render the two images (image1.EXT, image2.EXT); matches.txt then holds true correspondences "
                "of the rendered surfaces");
  cmd->add_option("--image-format", opt->image_format, "png | jpg (with --render)")
      ->check(CLI::IsMember({"png", "jpg"}))
      ->capture_default_str();
  cmd->add_option("--jpeg-quality", opt->jpeg_quality, "JPEG quality (with --image-format jpg)")
      ->check(integer_range(1, 100))
      ->capture_default_str();
  cmd->add_option("--supersample", opt->supersample, "Samples per pixel along each axis (with --render)")
      ->check(integer_range(1, 8))
      ->capture_default_str();
  auto* views = cmd->add_option("--collection", opt->collection.views,
                                 "Render a collection of N views of --scenes rooms (images and truth.json with every "
                                 "pair's overlap) instead of a pair")
                     ->check(integer_range(2, 100000));
  views->excludes(cmd->get_option("--scene"), cmd->get_option("--plane-fraction"), cmd->get_option("--size1"),
                  cmd->get_option("--size2"), cmd->get_option("--lambda1"), cmd->get_option("--lambda2"),
                  cmd->get_option("--noise"), cmd->get_option("--outliers"), cmd->get_option("--n"));
  cmd->add_option("--scenes", opt->collection.scenes, "--collection: rooms the views are spread over (default: N/50 rounded up)")
      ->check(integer_range(1, 100000))
      ->needs(views);
  cmd->add_option("--size", opt->collection_size, "--collection: the images' size")
      ->check(size_validator())
      ->capture_default_str()
      ->needs(views);
  cmd->add_option("--lambda", opt->collection.lambda, "--collection: the views' division-model λ, normalised units")
      ->check(finite_range(-10, 10))
      ->capture_default_str()
      ->needs(views);
  cmd->add_option("--hfov", opt->collection.hfov_deg, "--collection: horizontal field of view in degrees (before distortion)")
      ->check(finite_range(10.0, 150.0))
      ->capture_default_str()
      ->needs(views);
  run = [opt]() -> int {
    if (opt->collection.views > 0) return write_collection_command(*opt);
    synth::SceneParams p = opt->params;
    p.scene = *synth::parse_scene(opt->scene);
    parse_size(opt->size1, p.width1, p.height1);
    parse_size(opt->size2, p.width2, p.height2);
    if (opt->render) {
      // The render holds supersample² samples a pixel of both images: bounded like a decoded image.
      const uint64_t samples = uint64_t(opt->supersample) * opt->supersample;
      for (const auto& [flag, w, h] : {std::tuple{"--size1", p.width1, p.height1}, std::tuple{"--size2", p.width2, p.height2}})
        if (uint64_t(w) * h * samples > imaging::max_image_pixels())
          throw InputError(std::string(flag) + ": " + std::to_string(w) + "x" + std::to_string(h) + " at " +
                           std::to_string(opt->supersample) + "x supersampling is more than the limit of " +
                           std::to_string(imaging::max_image_pixels()) + " pixels to render (RADMATCH_MAX_PIXELS raises it)");
    }
    const synth::Scene scene = synth::generate(p);
    std::error_code ec;
    std::filesystem::create_directories(opt->out, ec);
    if (ec) throw IoError(opt->out + ": cannot create folder: " + ec.message());
    std::vector<synth::Correspondence> matches = scene.matches;
    if (opt->render) {
      synth::RenderOptions ro;
      ro.supersample = opt->supersample;
      const synth::RenderedScene rendered = synth::render_scene(scene.truth, ro);
      synth::write_rendered_scene(opt->out, scene, rendered, opt->image_format, opt->jpeg_quality);
      matches = rendered.matches;
    } else {
      synth::write_scene(opt->out, scene);
    }
    int inliers = 0;
    for (const auto& c : matches) inliers += c.inlier;
    std::cout << "synth: " << synth::scene_name(p.scene) << " scene, " << matches.size() << " correspondences ("
              << inliers << " inliers) -> " << opt->out << "/matches.txt, " << opt->out << "/truth.json";
    if (opt->render)
      std::cout << ", " << opt->out << "/image1." << opt->image_format << ", " << opt->out << "/image2."
                << opt->image_format;
    std::cout << "\n";
    return kOk;
  };
  cmd->callback([] {});
}

}  // namespace radmatch::cli
