#include "pipeline/calibrate_pooled.h"

#include <chrono>
#include <cmath>
#include <optional>

#include "pipeline/board_focal.h"

namespace radmatch {

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

}  // namespace

PooledLambdaOptions pooled_options(const CalibrateOptions& o, double threshold_px) {
  PooledLambdaOptions po;
  po.threshold_px = threshold_px;
  po.max_lambda_sigma = o.max_lambda_sigma;
  po.centre_sigma = o.centre_px ? 0.0 : o.centre_sigma;  // a centre the user gave is exact
  po.lambda_range = LambdaRange{o.lambda_min, o.lambda_max};
  po.seed = o.pair.estimate.ransac.seed;
  return po;
}

void apply_pooled(const PooledLambda& p, const std::string& method, CalibrateResult* r) {
  r->method = method;
  r->pooled = p;
  r->found = p.found;
  r->failure = p.failure;
  r->lambda = p.lambda;
  r->lambda_sigma = p.lambda_sigma;
  r->lambda_sigma_fit = p.lambda_sigma_fit;
  r->lambda_sigma_covariance.reset();
  if (p.lambda_sigma_fit)
    r->lambda_sigma_covariance = std::hypot(*p.lambda_sigma_fit, p.lambda_sigma_centre.value_or(0.0));
  r->lambda_sigma_spread = p.lambda_sigma_spread;
  r->halves_lambda = p.halves_lambda;
  r->halves_sigma = p.halves_sigma;
  r->lambda_determined = p.lambda_determined;
  r->reason = p.found ? p.reason : p.failure;
  r->rms_px = p.rms_px;
  r->observations = p.correspondences;
  r->windows.clear();
  r->tracks = 0;
  r->track_observations = 0;
  r->centre_px = r->frame.center;
  r->centre_fitted = false;
  r->centre_sigma_px.reset();
  // The pairs' models do not give a focal length (each is an F or H of its own).
  r->focal_sigma_px.reset();
  r->focal_determined = false;
}

CalibrateResult calibrate_board(FrameSource& source, const std::string& input, const CalibrateOptions& o) {
  o.check();
  const auto t0 = Clock::now();
  CalibrateResult r;
  r.input = input;
  r.video = source.is_video();
  r.every = source.every();
  r.method = "board";
  std::optional<double> exif_focal;
  std::vector<std::optional<std::vector<Eigen::Vector2d>>> corners;
  const int total = expected_views(source, o);
  while (auto image = source.next()) {
    CalibrateView& view = add_view(*image, source, o, &r, &exif_focal);
    corners.push_back(find_board_corners(image->grey, *o.board));
    view.board_corners = corners.back() ? o.board->corners() : 0;
    if (o.progress) o.progress("board", static_cast<int>(r.views.size()), total);
  }
  r.frames_read = static_cast<int>(r.views.size());
  r.frames_failed = source.failed_frames();
  r.timing_ms.emplace_back("detect_board", ms_since(t0));
  r.focal_px = o.focal_px.value_or(exif_focal.value_or(0.0));
  r.focal_source = o.focal_px ? "option" : exif_focal ? "exif_35mm" : "none";

  // Each view with the board: the board's grid (corner k at column k % cols, row k / cols) to
  // the view, an H bent by the lens.
  std::vector<Eigen::Vector2d> grid;
  for (int k = 0; k < o.board->corners(); ++k) grid.emplace_back(k % o.board->columns, k / o.board->columns);
  std::vector<PooledPairInput> pairs;
  for (int v = 0; v < r.frames_read; ++v)
    if (corners[v]) pairs.push_back({-1, v, grid, *corners[v], ModelKind::H, true});
  const auto t1 = Clock::now();
  // Corners are sub-pixel; the threshold leaves room for a lens the one-parameter model fits
  // to a pixel or two at the corners of the image.
  const PooledLambda p = estimate_pooled_lambda(pairs, r.frame, pooled_options(o, 3.0));
  r.timing_ms.emplace_back("pooled", ms_since(t1));
  apply_pooled(p, "board", &r);
  r.pairs_verified = p.pairs_used;
  r.pairs_failed = static_cast<int>(pairs.size()) - p.pairs_used;
  std::vector<Eigen::Matrix3d> boards;  // the used views' board-to-view H's
  for (const PooledPairEstimate& pe : p.pairs)
    if (pe.used) {
      r.views[pe.view2].used = true;
      if (pe.model) boards.push_back(*pe.model);
    }
  // The focal length from the boards (board_focal.h), unless given; determined as for tracks.
  if (!o.focal_px && p.found)
    if (const auto f = board_focal(boards)) {
      r.focal_px = f->focal * r.frame.scale;
      r.focal_source = "board";
      if (f->sigma) r.focal_sigma_px = *f->sigma * r.frame.scale;
      r.focal_determined = r.focal_sigma_px && *r.focal_sigma_px <= o.max_focal_sigma * r.focal_px;
    }
  if (!r.found && r.frames_read < 2) r.failure = r.reason = "fewer than two views";
  r.timing_ms.emplace_back("total", ms_since(t0));
  return r;
}

}  // namespace radmatch
