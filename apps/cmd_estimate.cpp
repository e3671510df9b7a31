// `radmatch estimate MATCHES`: robust two-view estimation from a correspondence file.

#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>

#include "cli_common.h"
#include "io/errors.h"
#include "imaging/image_file.h"
#include "io/matches_file.h"
#include "io/paths.h"
#include "pipeline/estimate_pipeline.h"
#include "report/report.h"

namespace radmatch::cli {

namespace {

// `center`: the --center1/--center2 text, checked at parsing (point_validator).
ImageInfo image_info(const std::string& path, int width, int height, const std::optional<Eigen::Vector2d>& center) {
  ImageInfo im;
  static_cast<ImageFrame&>(im) = ImageFrame::for_image(width, height, center);
  im.path = path;
  return im;
}

void read_image_size(const std::string& path, int* w, int* h) {
  if (!std::filesystem::exists(path)) throw InputError(path + ": no such file");
  const cv::Size size = imaging::stored_image_size(imaging::read_file_bytes(path), path);
  *w = size.width;
  *h = size.height;
}

}  // namespace

void add_estimate_command(CLI::App& app, Action& run) {
  auto* cmd = app.add_subcommand("estimate", "Robust F (E with --focal) and/or H with radial distortion from a correspondence file");
  struct Options {
    std::string matches, size1, size2, image1, image2;
    CenterFlags centers;
    bool strict = false;
    int score_column = 0;
    EstimateCliOptions est;
  };
  auto opt = std::make_shared<Options>();
  cmd->add_option("MATCHES", opt->matches, "Correspondences: x1 y1 x2 y2 [ignored or --score-column...] per line, '#' comments")->required();
  auto* s1 = cmd->add_option("--size1", opt->size1, "Image 1 size WxH")->check(size_validator());
  auto* s2 = cmd->add_option("--size2", opt->size2, "Image 2 size WxH")->check(size_validator());
  auto* i1 = cmd->add_option("--image1", opt->image1, "Image 1 (its size is read)");
  auto* i2 = cmd->add_option("--image2", opt->image2, "Image 2 (its size is read)");
  s1->excludes(i1);
  s2->excludes(i2);
  opt->centers.add_to(cmd);
  cmd->add_flag("--strict", opt->strict,
                "Refuse a correspondence with a point outside its image (default: keep those within 2 px of the "
                "border, drop farther ones with a warning)");
  cmd->add_option("--score-column", opt->score_column,
                  "1-based column of MATCHES holding a match quality, higher is better (e.g. NCC, 1 - SIFT ratio): "
                  "RANSAC samples by PROSAC in its order (default: none, uniform sampling)")
      ->check(integer_range(5, 1000000));
  add_estimate_options(cmd, &opt->est);
  run = [opt]() -> int {
    if ((opt->size1.empty() && opt->image1.empty()) || (opt->size2.empty() && opt->image2.empty()))
      throw InputError("estimate: give the image sizes with --size1/--size2 or --image1/--image2");
    int w1 = 0, h1 = 0, w2 = 0, h2 = 0;
    if (!opt->image1.empty()) read_image_size(opt->image1, &w1, &h1); else parse_size(opt->size1, w1, h1);
    if (!opt->image2.empty()) read_image_size(opt->image2, &w2, &h2); else parse_size(opt->size2, w2, h2);
    EstimateOptions eo = to_estimate_options(opt->est);
    // A distortion centre given is taken as known exactly (no centre part for it in λ's σ).
    opt->centers.apply(&eo);
    if (opt->est.json != "-")
      refuse_overwriting_input(opt->est.json, {opt->matches, opt->image1, opt->image2}, "--json " + opt->est.json);
    MatchesFile m = read_matches_file(opt->matches, opt->score_column);
    const BorderScreen border = screen_matches_to_images(m, opt->matches, w1, h1, w2, h2, opt->strict);
    if (border.dropped > 0) {
      std::ostringstream warn;
      warn << "radmatch: warning: " << opt->matches << ": " << border.dropped << " correspondence"
           << (border.dropped == 1 ? "" : "s") << " with a point more than " << kBorderTolerancePx
           << " px outside its image dropped (first: line " << border.first_line << ", point (" << border.first_point.x()
           << ", " << border.first_point.y() << ") of image " << border.first_image << ")\n";
      std::cerr << warn.str();
    }
    EstimateInput in;
    check_given_center(opt->image1.empty() ? "image 1" : opt->image1, w1, h1, eo, 1);
    check_given_center(opt->image2.empty() ? "image 2" : opt->image2, w2, h2, eo, 2);
    in.image1 = image_info(opt->image1, w1, h1, eo.centers[0]);
    in.image2 = image_info(opt->image2, w2, h2, eo.centers[1]);
    in.x1 = m.x1;
    in.x2 = m.x2;
    in.scores = m.scores;
    require_minimal_sample(in, eo, opt->matches);
    const TwoViewEstimate r = estimate_two_view(in, eo);
    ReportContext context("estimate");
    context.matches_file = opt->matches;
    context.dropped_lines = border.dropped_lines;
    write_report(opt->est.json, estimate_report_json(r, context));
    print_summary(opt->est.json == "-" ? std::cerr : std::cout, r, m.size(), total_ms(r.timing_ms));
    return r.found ? kOk : kNoModel;
  };
}

}  // namespace radmatch::cli
