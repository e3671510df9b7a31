#include "estimate.h"

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <utility>

#include "convert.h"
#include "io/errors.h"
#include "io/matches_file.h"
#include "pipeline/estimate_pipeline.h"
#include "pipeline/pair_pipeline.h"
#include "report/report.h"

namespace radmatch::python {

namespace {

std::string text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// The keyword arguments estimate and pair share, as the options of `radmatch estimate`, with
// the library's defaults (EstimateOptions).
std::string estimate_keywords() {
  const EstimateOptions d;
  return "model='auto' ('F', 'E', 'H', 'FH', 'auto'), distortion=None ('shared', 'separate', 'none'; default shared "
         "for equal image sizes), solver=None (a generator's name, radmatch.solvers()), threshold=None (pixels; "
         "default " + text(d.threshold.f_px) + " for F, " + text(d.threshold.h_px) + " for H), focal=None or "
         "focal1=None, focal2=None (pixels: E in place of F), confidence=" + text(d.ransac.confidence) +
         ", max_iterations=" + std::to_string(d.ransac.max_iterations) + ", seed=" + std::to_string(d.ransac.seed) +
         ", lambda_selection='ransac' ('ransac', 'voting'), lambda_range=(" + text(d.lambda_range.min) + ", " +
         text(d.lambda_range.max) + "), refine=True, second_motion=True";
}

std::string pair_keywords() {
  const PairOptions d;
  return "matcher='auto' ('ncc', 'sift', 'auto'), window=None (N or (W, H) pixels; default by the image size), "
         "ncc_threshold=" + text(d.ncc.threshold) + ", patch_radius=" + std::to_string(d.ncc.patch_radius) +
         ", candidates=1, max_points=" + std::to_string(d.harris.max_points) + ", max_features=" +
         std::to_string(d.sift.max_features) + ", ratio=" + text(d.sift.ratio) + ", sift_mutual=" +
         (d.sift.mutual ? "True" : "False") + ", consensus=" + (d.consensus_filter ? "True" : "False") +
         ", coarse_to_fine=" + (d.coarse_to_fine ? "True" : "False") +
         ", guided=True (as `radmatch pair`), exif_focal=False, min_verified=" + std::to_string(d.min_verified) + ", ";
}

template <typename Enum>
Enum parse_choice(const std::optional<std::string>& value, const char* key, Enum fallback,
                  std::initializer_list<std::pair<const char*, Enum>> choices) {
  if (!value) return fallback;
  std::string names;
  for (const auto& [name, e] : choices) {
    if (*value == name) return e;
    names += std::string(names.empty() ? "" : ", ") + name;
  }
  throw OptionError(key, "expected one of " + names + ", got '" + *value + "'");
}

EstimateOptions estimate_options(Kwargs& kw) {
  EstimateOptions o;
  o.model = parse_choice(kw.take<std::string>("model"), "model", ModelRequest::Auto,
                         {{"F", ModelRequest::F}, {"E", ModelRequest::E}, {"H", ModelRequest::H},
                          {"FH", ModelRequest::FH}, {"auto", ModelRequest::Auto}});
  if (const auto d = kw.take<std::string>("distortion")) {
    o.distortion = parse_distortion_mode(*d);
    if (!o.distortion) throw OptionError("distortion", "expected one of shared, separate, none, got '" + *d + "'");
  }
  kw.take_into("solver", &o.solver);
  if (const auto t = kw.take<double>("threshold")) o.threshold.f_px = o.threshold.h_px = *t;
  const auto focal = kw.take<double>("focal"), focal1 = kw.take<double>("focal1"), focal2 = kw.take<double>("focal2");
  if (focal && (focal1 || focal2)) throw OptionError("focal", "excludes focal1 and focal2");
  o.focal1_px = focal ? focal : focal1;
  o.focal2_px = focal ? focal : focal2;
  if (focal && !(std::isfinite(*focal) && *focal > 0.0))
    throw OptionError("focal", "must be a positive number of pixels");
  kw.take_into("confidence", &o.ransac.confidence);
  kw.take_into("max_iterations", &o.ransac.max_iterations);
  if (const auto seed = kw.take<long long>("seed")) {
    if (*seed < 0) throw OptionError("seed", "must not be negative");
    o.ransac.seed = static_cast<uint64_t>(*seed);
  }
  o.lambda_selection = parse_choice(kw.take<std::string>("lambda_selection"), "lambda_selection", LambdaSelection::Ransac,
                                    {{"ransac", LambdaSelection::Ransac}, {"voting", LambdaSelection::Voting}});
  if (const auto r = kw.take<std::pair<double, double>>("lambda_range")) o.lambda_range = {r->first, r->second};
  kw.take_into("refine", &o.refinement.enabled);
  kw.take_into("second_motion", &o.second_motion);
  o.check();
  return o;
}

ImageInfo image_info(const py::handle& size, const py::object& center, const char* size_name, const char* center_name) {
  const auto [w, h] = size_from(size, size_name);
  ImageInfo im;
  static_cast<ImageFrame&>(im) = ImageFrame::for_image(w, h);
  if (!center.is_none()) {
    const std::vector<Eigen::Vector2d> c = points_from(py::make_tuple(center), center_name);
    im.center = c[0];
  }
  return im;
}

py::object estimate(const py::handle& x1, const py::handle& x2, const py::handle& size1, const py::handle& size2,
                    const py::kwargs& kwargs) {
  Kwargs kw(kwargs, "estimate");
  EstimateInput in;
  const py::object center1 = kw.take_object("center1"), center2 = kw.take_object("center2");
  in.image1 = image_info(size1, center1, "size1", "center1");
  in.image2 = image_info(size2, center2, "size2", "center2");
  const py::object scores = kw.take_object("scores");
  const bool strict = kw.take<bool>("strict").value_or(false);
  EstimateOptions o = estimate_options(kw);
  // Both distortion centres given: taken as known exactly (no centre part in λ's σ), as the CLI.
  if (!center1.is_none() && !center2.is_none()) o.center_sigma = 0.0;
  kw.finish();

  MatchesFile m;
  m.x1 = points_from(x1, "x1");
  m.x2 = points_from(x2, "x2");
  if (m.x1.size() != m.x2.size())
    throw py::value_error("x1, x2: " + std::to_string(m.x1.size()) + " and " + std::to_string(m.x2.size()) +
                          " points, expected as many in both");
  for (int i = 0; i < m.size(); ++i) m.line_numbers.push_back(i);
  if (!scores.is_none()) {
    m.scores = scores.cast<std::vector<double>>();
    if (m.scores.size() != m.x1.size())
      throw py::value_error("scores: " + std::to_string(m.scores.size()) + " scores for " +
                            std::to_string(m.x1.size()) + " correspondences");
  }
  // Points outside their image as `radmatch estimate` treats them; the rows are 0-based.
  const BorderScreen border = screen_matches_to_images(m, "correspondences", in.image1.width, in.image1.height,
                                                       in.image2.width, in.image2.height, strict);
  if (border.dropped > 0) {
    const std::string warning = std::to_string(border.dropped) + " correspondence" + (border.dropped == 1 ? "" : "s") +
                                " with a point more than " + std::to_string(static_cast<int>(kBorderTolerancePx)) +
                                " px outside its image dropped (first: row " + std::to_string(border.first_line) +
                                " of x" + std::to_string(border.first_image) + "); the report's dropped_rows lists them";
    if (PyErr_WarnEx(PyExc_UserWarning, warning.c_str(), 1) < 0) throw py::error_already_set();  // -W error
  }
  in.x1 = std::move(m.x1);
  in.x2 = std::move(m.x2);
  in.scores = std::move(m.scores);
  require_minimal_sample(in, o, "x1, x2");
  TwoViewEstimate r;
  {
    py::gil_scoped_release release;
    r = estimate_two_view(in, o);
  }
  nlohmann::json report = estimate_report_json(r, ReportContext("estimate"));
  report["dropped_rows"] = border.dropped_lines;
  return json_to(report);
}

py::object pair(const std::filesystem::path& path1, const std::filesystem::path& path2,
               const py::kwargs& kwargs) {
  Kwargs kw(kwargs, "pair");
  PairOptions po;
  po.matcher = parse_choice(kw.take<std::string>("matcher"), "matcher", MatcherKind::Auto,
                            {{"ncc", MatcherKind::Ncc}, {"sift", MatcherKind::Sift}, {"auto", MatcherKind::Auto}});
  if (const py::object window = kw.take_object("window"); !window.is_none()) {
    if (py::isinstance<py::int_>(window)) {
      po.ncc.window_width = po.ncc.window_height = window.cast<int>();
    } else {
      const auto [w, h] = size_from(window, "window");
      po.ncc.window_width = w;
      po.ncc.window_height = h;
    }
  }
  kw.take_into("ncc_threshold", &po.ncc.threshold);
  kw.take_into("patch_radius", &po.ncc.patch_radius);
  if (const auto k = kw.take<int>("candidates")) {
    po.ncc.max_candidates = *k;
    po.ncc.mutual = *k == 1;
  }
  kw.take_into("max_points", &po.harris.max_points);
  kw.take_into("max_features", &po.sift.max_features);
  kw.take_into("ratio", &po.sift.ratio);
  kw.take_into("sift_mutual", &po.sift.mutual);
  kw.take_into("consensus", &po.consensus_filter);
  kw.take_into("coarse_to_fine", &po.coarse_to_fine);
  po.guided = true;  // `radmatch pair`'s default
  kw.take_into("guided", &po.guided);
  kw.take_into("exif_focal", &po.exif_focal);
  kw.take_into("min_verified", &po.min_verified);
  po.estimate = estimate_options(kw);
  kw.finish();
  PairOutcome out;
  {
    py::gil_scoped_release release;
    out = match_pair_files(path1.string(), path2.string(), po);
  }
  return json_to(pair_report_json(out, ReportContext("pair")));
}

}  // namespace

void bind_estimate(py::module_& m) {
  m.def("estimate", &estimate, py::arg("x1"), py::arg("x2"), py::arg("size1"), py::arg("size2"),
        (std::string("estimate(x1, x2, size1, size2, **options) -> dict\n\n"
                     "Robust two-view estimation as `radmatch estimate`: x1, x2 are N×2 arrays of corresponding "
                     "points in pixels of the distorted images, size1, size2 the images' (width, height). Returns the "
                     "JSON report as a dict (README, \"The JSON report\"), with dropped_rows: the 0-based rows not "
                     "estimated on (a point more than 2 px outside its image; strict=True raises instead). "
                     "Options: center1=None, center2=None ((x, y) distortion centres in pixels), scores=None (one "
                     "quality per correspondence, higher is better: PROSAC sampling), strict=False, ") +
         estimate_keywords() + ".")
            .c_str());
  m.def("pair", &pair, py::arg("path1"), py::arg("path2"),
        (std::string("pair(path1, path2, **options) -> dict\n\n"
                     "Two photos in, as `radmatch pair`: interest points, putative matches and the robust estimation. "
                     "Returns the JSON report as a dict. Options: ") +
         pair_keywords() + estimate_keywords() + ".")
            .c_str());
}

}  // namespace radmatch::python
