// `radmatch pair A B`: two photos in; verified matches, the two-view geometry and the lens
// distortion out (src/pipeline/pair_pipeline.h), with pictures to look at.

#include <cstdio>
#include <filesystem>
#include <iostream>

#include "cli_common.h"
#include "features/draw_matches.h"
#include "imaging/codecs.h"
#include "imaging/warp_image.h"
#include "io/atomic_file.h"
#include "io/errors.h"
#include "io/paths.h"
#include "pipeline/pair_pipeline.h"
#include "report/report.h"

namespace radmatch::cli {

namespace {

namespace fs = std::filesystem;

void check_output_image(const std::string& out, const std::string& option, const std::vector<std::string>& inputs) {
  if (out.empty()) return;
  if (!imaging::have_image_writer(out)) throw InputError(option + " " + out + ": not an image format OpenCV writes (use .png or .jpg)");
  refuse_overwriting_input(out, inputs, option + " " + out);
}

void write_image(const std::string& path, const cv::Mat& image) {
  std::vector<uchar> buf;
  const std::string ext = fs::path(path).extension().string();
  if (!imaging::encode_bytes(ext, image, &buf)) throw IoError(path + ": cannot encode the image");
  write_file_atomically(path, std::string(buf.begin(), buf.end()));
}

// The pictures show the inliers of the reported model (TwoViewEstimate::reported_model).
std::vector<DrawnMatch> drawn_matches(const TwoViewEstimate& r) {
  std::vector<DrawnMatch> d(r.matches.size());
  for (size_t i = 0; i < d.size(); ++i) d[i] = {r.matches[i].x1, r.matches[i].x2, false};
  if (const ModelEstimate* m = r.reported_model())
    for (int i : m->inlier_indices) d[i].inlier = true;
  return d;
}

DivisionCamera camera_of(const ImageInfo& im, double lambda) {
  return DivisionCamera::for_image(im.width, im.height, lambda, im.center);
}

}  // namespace

void add_pair_command(CLI::App& app, Action& run) {
  auto* cmd = app.add_subcommand("pair", "Match two photos: verified matches, F and/or H, and the lens distortion");
  struct Options {
    std::string a, b, matcher = "auto", window, draw, draw_undistorted, undistort_dir;
    CenterFlags centers;
    PairOptions pair;
    EstimateCliOptions est;
    int candidates = 1;
    bool no_consensus = false, exif_focal = false, no_coarse = false, no_guided = false;
  };
  auto opt = std::make_shared<Options>();
  cmd->add_option("A", opt->a, "Image 1 (any format OpenCV reads)")->required();
  cmd->add_option("B", opt->b, "Image 2")->required();
  cmd->add_option("--matcher", opt->matcher, "ncc (correlation windows) | sift (descriptors) | auto (ncc, then sift "
                                             "when ncc verifies too few matches)")
      ->check(CLI::IsMember({"ncc", "sift", "auto"}))
      ->capture_default_str();
  cmd->add_option("--window", opt->window, "NCC search window N or WxH in pixels (default 100 up to 1 MP, growing "
                                           "with the square root of the image area)");
  cmd->add_option("--ncc-threshold", opt->pair.ncc.threshold, "Minimum normalised cross-correlation")
      ->check(finite_range(-1.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--patch-radius", opt->pair.ncc.patch_radius, "NCC patch radius, (2r+1)² pixels")
      ->check(integer_range(1, 30))
      ->capture_default_str();
  cmd->add_option("--candidates", opt->candidates, "NCC: 1 keeps mutual best matches only; K > 1 keeps up to K "
                                                   "candidates per point of image 1 instead")
      ->check(integer_range(1, 20))
      ->capture_default_str();
  add_feature_caps(cmd, &opt->pair);
  cmd->add_option("--ratio", opt->pair.sift.ratio, "SIFT ratio test")->check(finite_range(0.1, 1.0))->capture_default_str();
  cmd->add_flag("--sift-mutual", opt->pair.sift.mutual, "SIFT: keep only mutual best matches (after the ratio test)");
  cmd->add_flag("--no-consensus", opt->no_consensus, "Skip the motion-consensus filter ahead of RANSAC");
  cmd->add_flag("--no-guided", opt->no_guided,
                "Skip guided re-matching (correlation matches near the first model's prediction, then one more estimate)");
  cmd->add_flag("--no-coarse-to-fine", opt->no_coarse,
                "NCC: centre the search windows at the same position, not where the coarse level's motion predicts");
  cmd->add_option("--min-verified", opt->pair.min_verified, "auto: inliers NCC must verify, else SIFT runs")
      ->check(integer_range(0, 1000000))
      ->capture_default_str();
  add_estimate_options(cmd, &opt->est);
  opt->centers.add_to(cmd);
  cmd->add_flag("--exif-focal", opt->exif_focal,
                "Estimate E with the focal lengths from both photos' EXIF (35 mm equivalent), when no --focal is given");
  cmd->add_option("--draw", opt->draw, "Write the images side by side with inliers (green) and outliers (red)");
  cmd->add_option("--draw-undistorted", opt->draw_undistorted, "The same after undistortion with the estimated λs");
  cmd->add_option("--undistort", opt->undistort_dir, "Write both undistorted images into this folder");
  run = [opt]() -> int {
    PairOptions po = opt->pair;
    po.matcher = opt->matcher == "ncc" ? MatcherKind::Ncc : opt->matcher == "sift" ? MatcherKind::Sift : MatcherKind::Auto;
    po.ncc.mutual = opt->candidates == 1;
    po.ncc.max_candidates = opt->candidates;
    po.consensus_filter = !opt->no_consensus;
    po.exif_focal = opt->exif_focal;
    po.coarse_to_fine = !opt->no_coarse;
    po.guided = !opt->no_guided;
    if (!opt->window.empty()) {
      int w = 0, h = 0;
      if (parse_size(opt->window, w, h)) {
        po.ncc.window_width = w;
        po.ncc.window_height = h;
      } else if (std::sscanf(opt->window.c_str(), "%d", &w) == 1 && w > 0 && std::to_string(w) == opt->window) {
        po.ncc.window_width = po.ncc.window_height = w;
      } else {
        throw InputError("--window: expected N or WxH in pixels, got '" + opt->window + "'");
      }
    }
    po.estimate = to_estimate_options(opt->est);
    opt->centers.apply(&po.estimate);
    check_output_image(opt->draw, "--draw", {opt->a, opt->b});
    check_output_image(opt->draw_undistorted, "--draw-undistorted", {opt->a, opt->b});
    if (opt->est.json != "-") refuse_overwriting_input(opt->est.json, {opt->a, opt->b}, "--json " + opt->est.json);
    // --undistort's two outputs, checked against both inputs before any work.
    std::array<std::string, 2> undistorted;
    if (!opt->undistort_dir.empty()) {
      std::string s1 = fs::path(opt->a).stem().string(), s2 = fs::path(opt->b).stem().string();
      if (s1 == s2) {
        s1 += "_1";
        s2 += "_2";
      }
      undistorted = {opt->undistort_dir + "/" + s1 + "_undistorted.png", opt->undistort_dir + "/" + s2 + "_undistorted.png"};
      for (const std::string& p : undistorted) refuse_overwriting_input(p, {opt->a, opt->b});
    }

    LoadedImage im1, im2;
    PairOutcome out = match_pair_files(opt->a, opt->b, po, &im1, &im2);
    const TwoViewEstimate& rep = out.estimate();
    ReportContext context("pair");
    std::ostream& text = opt->est.json == "-" ? std::cerr : std::cout;
    char line[512];
    std::snprintf(line, sizeof line, "matcher %s%s: %zu and %zu keypoints, %zu putative matches\n",
                  matcher_name(out.result.matcher), po.matcher == MatcherKind::Auto ? " (auto)" : "",
                  out.result.k1.size(), out.result.k2.size(), out.result.putative.size());
    text << line;
    if (!out.fallback_reason.empty()) text << out.fallback_reason << "\n";
    if (!out.result.guided_skipped.empty()) text << "guided re-matching skipped: " << out.result.guided_skipped << "\n";
    for (const LoadedImage* im : {&im1, &im2})
      if (im->exif_orientation != 1) text << im->path << ": EXIF orientation " << im->exif_orientation << " applied\n";
    if (rep.focal_px && rep.focal_source == "exif_35mm") {
      std::snprintf(line, sizeof line, "focal lengths from EXIF (35 mm equivalent %.0f and %.0f mm): %.1f and %.1f px\n",
                    *im1.focal_35mm, *im2.focal_35mm, rep.focal_px->x(), rep.focal_px->y());
      text << line;
    }

    // Pictures.
    if (!opt->draw.empty()) write_image(opt->draw, draw_matches(im1.colour, im2.colour, drawn_matches(rep)));
    const ModelEstimate* m = rep.reported_model();
    if ((!opt->draw_undistorted.empty() || !opt->undistort_dir.empty()) && !m)
      text << "no model: --draw-undistorted and --undistort skipped\n";
    if (m && (!opt->draw_undistorted.empty() || !opt->undistort_dir.empty())) {
      const auto u1 = imaging::undistort_whole_image(im1.colour, camera_of(rep.images[0], m->lambda1));
      const auto u2 = imaging::undistort_whole_image(im2.colour, camera_of(rep.images[1], m->lambda2));
      if (!opt->draw_undistorted.empty()) {
        std::vector<DrawnMatch> d;
        for (const auto& dm : drawn_matches(rep)) {
          const auto a = u1.map_point(dm.x1), b = u2.map_point(dm.x2);
          if (a && b) d.push_back({*a, *b, dm.inlier});
        }
        write_image(opt->draw_undistorted, draw_matches(u1.image, u2.image, d));
      }
      if (!opt->undistort_dir.empty()) {
        std::error_code ec;
        fs::create_directories(opt->undistort_dir, ec);
        if (ec) throw IoError(opt->undistort_dir + ": cannot create folder: " + ec.message());
        write_image(undistorted[0], u1.image);
        write_image(undistorted[1], u2.image);
        context.undistorted_images = undistorted;
      }
    }
    write_report(opt->est.json, pair_report_json(out, context));
    print_summary(text, rep, static_cast<int>(rep.matches.size()), total_ms(out.timing_ms));
    std::string stages;
    for (const auto& [stage, ms] : out.timing_ms) {
      if (stage == "total") continue;
      std::snprintf(line, sizeof line, "%s%s %.1f", stages.empty() ? "stages (ms): " : ", ", stage.c_str(), ms);
      stages += line;
    }
    text << stages << "\n";
    return out.found() ? kOk : kNoModel;
  };
}

}  // namespace radmatch::cli
