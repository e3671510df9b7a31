// radmatch features: the front end's features of many images into a feature cache, as a step of
// its own (pipeline/feature_extraction.h); rank/pair runs with the same --cache then detect nothing.
#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "cli_common.h"
#include "imaging/image_folder.h"
#include "io/errors.h"
#include "pipeline/feature_extraction.h"
#include "progress.h"

namespace radmatch::cli {

void add_features_command(CLI::App& app, Action& run) {
  auto* cmd = app.add_subcommand(
      "features", "Detect and store the features of images in a feature cache, for later rank/pair runs with --cache");
  struct Options {
    std::vector<std::string> inputs;
    std::string cache_dir, matcher = "auto";
    int jobs = 0;
    PairOptions pair;
  };
  auto opt = std::make_shared<Options>();
  cmd->add_option("IMAGES", opt->inputs, "Images and/or folders of images")->required();
  cmd->add_option("--cache", opt->cache_dir, "The feature cache folder (created if missing), as rank's --cache")
      ->required();
  cmd->add_option("--jobs,-j", opt->jobs, "Images worked on in parallel (default: the number of cores)")
      ->check(integer_range(1, 1024));
  cmd->add_option("--matcher", opt->matcher, "Which features: ncc (Harris corners), sift, auto (both)")
      ->check(CLI::IsMember({"ncc", "sift", "auto"}))
      ->capture_default_str();
  add_feature_caps(cmd, &opt->pair);  // as rank's: the same caps give the same cache keys
  run = [opt]() -> int {
    const std::vector<std::string> images = imaging::expand_image_inputs(opt->inputs);
    if (images.empty()) throw InputError("features: no images among the inputs");
    FeatureExtractionOptions fo;
    fo.pair = opt->pair;
    fo.harris = opt->matcher != "sift";
    fo.sift = opt->matcher != "ncc";
    fo.cache_dir = opt->cache_dir;
    fo.jobs = opt->jobs > 0 ? opt->jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    ProgressBar progress("features");
    fo.on_error = [&](const std::string& line) { progress.print_line("radmatch: " + line); };
    fo.on_progress = [&](int finished, int total) { progress.update(finished, total); };
    const FeatureExtractionResult r = extract_features(images, fo);
    progress.finish();
    std::printf("features: %d images, %d feature sets computed, %d already in the cache, %d images failed, in %.1f s -> %s\n",
                r.images, r.computed, r.cached, r.failed, r.seconds, opt->cache_dir.c_str());
    if (r.unwritten > 0) {
      std::fprintf(stderr, "radmatch: %s: %d feature sets could not be written to the cache\n", opt->cache_dir.c_str(),
                   r.unwritten);
      return kIoFailure;
    }
    return r.failed > 0 ? kBadInput : kOk;
  };
}

}  // namespace radmatch::cli
