#include "features/ncc_matcher.h"

#include <Eigen/SVD>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>

namespace radmatch {

Eigen::Vector2d MotionField::predict(const Eigen::Vector2d& x) const {
  const int n = static_cast<int>(from.size()), kk = std::min(k, n);
  if (kk == 0) return x;
  // The kk nearest anchors by partial selection over all (a few hundred anchors at most).
  std::vector<std::pair<double, int>> d(n);
  for (int i = 0; i < n; ++i) d[i] = {(from[i] - x).squaredNorm(), i};
  std::nth_element(d.begin(), d.begin() + (kk - 1), d.end());
  std::vector<double> dx(kk), dy(kk);
  for (int j = 0; j < kk; ++j) {
    const Eigen::Vector2d m = to[d[j].second] - from[d[j].second];
    dx[j] = m.x();
    dy[j] = m.y();
  }
  std::nth_element(dx.begin(), dx.begin() + kk / 2, dx.end());
  std::nth_element(dy.begin(), dy.begin() + kk / 2, dy.end());
  return x + Eigen::Vector2d(dx[kk / 2], dy[kk / 2]);
}

int default_ncc_window(int width, int height) {
  const double mp = static_cast<double>(width) * height / 1e6;
  return static_cast<int>(std::lround(100.0 * std::sqrt(std::max(1.0, mp))));
}

namespace {

using PatchSet = NccPatches;

constexpr double kSmoothingPx = 0.8;  // the light smoothing of both images before correlating

cv::Mat smoothed(const cv::Mat& grey) {
  cv::Mat f;
  grey.convertTo(f, CV_32F);
  cv::GaussianBlur(f, f, cv::Size(0, 0), kSmoothingPx);
  return f;
}

// The image at (x, y) + warp·(u, v) for the patch's (u, v), row by row (bilinear); false when a
// sample falls outside the image's interior.
bool sample_warped(const cv::Mat& f, double x, double y, int r, const Eigen::Matrix2d& warp, float* out) {
  // The footprint's half-extent along x and y.
  const double ex = r * (std::abs(warp(0, 0)) + std::abs(warp(0, 1))), ey = r * (std::abs(warp(1, 0)) + std::abs(warp(1, 1)));
  if (x - ex < 1 || y - ey < 1 || x + ex > f.cols - 2 || y + ey > f.rows - 2) return false;
  int k = 0;
  for (int v = -r; v <= r; ++v)
    for (int u = -r; u <= r; ++u, ++k) {
      const double px = x + warp(0, 0) * u + warp(0, 1) * v, py = y + warp(1, 0) * u + warp(1, 1) * v;
      const int ix = static_cast<int>(std::floor(px)), iy = static_cast<int>(std::floor(py));
      const float ax = static_cast<float>(px - ix), ay = static_cast<float>(py - iy);
      const float* r0 = f.ptr<float>(iy) + ix;
      const float* r1 = f.ptr<float>(iy + 1) + ix;
      out[k] = (1 - ay) * ((1 - ax) * r0[0] + ax * r0[1]) + ay * ((1 - ax) * r1[0] + ax * r1[1]);
    }
  return true;
}

// One zero-mean unit-norm patch at a sub-pixel position on the grid `warp`; false if flat or
// too near the border.
bool sample_patch(const cv::Mat& f, double x, double y, int r, const Eigen::Matrix2d& warp, cv::Mat& patch, float* out) {
  const int side = 2 * r + 1, dim = side * side;
  if (warp.isIdentity(0.0)) {
    if (x < r + 1 || y < r + 1 || x > f.cols - r - 2 || y > f.rows - r - 2) return false;
    cv::getRectSubPix(f, cv::Size(side, side), cv::Point2f(static_cast<float>(x), static_cast<float>(y)), patch, CV_32F);
    std::copy_n(patch.ptr<float>(), dim, out);
  } else if (!sample_warped(f, x, y, r, warp, out)) {
    return false;
  }
  double sum = 0.0;
  for (int k = 0; k < dim; ++k) sum += out[k];
  const float mean = static_cast<float>(sum / dim);
  double ss = 0.0;
  for (int k = 0; k < dim; ++k) {
    out[k] -= mean;
    ss += static_cast<double>(out[k]) * out[k];
  }
  // Below ~0.5 grey levels of standard deviation the patch is flat: noise would decide.
  if (ss < 0.25 * dim) return false;
  const float inv = static_cast<float>(1.0 / std::sqrt(ss));
  for (int k = 0; k < dim; ++k) out[k] *= inv;
  return true;
}

}  // namespace

NccPatches prepare_ncc(const cv::Mat& grey, const std::vector<Keypoint>& kps, int r) {
  CV_Assert(grey.type() == CV_8UC1);
  PatchSet ps;
  ps.smoothed = smoothed(grey);
  const cv::Mat& f = ps.smoothed;
  ps.radius = r;
  const int side = 2 * r + 1;
  ps.dim = side * side;
  ps.data.assign(kps.size() * ps.dim, 0.0f);
  ps.valid.assign(kps.size(), 0);
  cv::Mat patch;
  for (size_t i = 0; i < kps.size(); ++i)
    ps.valid[i] = sample_patch(f, kps[i].px.x(), kps[i].px.y(), r, ps.warp, patch, ps.data.data() + i * ps.dim);
  return ps;
}

bool patch_warp_matters(const Eigen::Matrix2d& warp) {
  const double turn_deg = std::abs(std::atan2(warp(1, 0) - warp(0, 1), warp(0, 0) + warp(1, 1))) * 180.0 / M_PI;
  const Eigen::Vector2d sv = Eigen::JacobiSVD<Eigen::Matrix2d>(warp).singularValues();
  return turn_deg > 5.0 || sv.x() > 1.1 || sv.y() < 1.0 / 1.1;
}

Eigen::Matrix2d similarity_patch_warp(double rotation_deg, double scale) {
  if (!(scale > 0.0)) return Eigen::Matrix2d::Identity();
  const double t = rotation_deg * M_PI / 180.0;
  Eigen::Matrix2d W;
  W << scale * std::cos(t), -scale * std::sin(t), scale * std::sin(t), scale * std::cos(t);
  return patch_warp_matters(W) ? W : Eigen::Matrix2d::Identity();
}

namespace {

// base's image resampled per keypoint on the grid warp_of(i), from image_of(i).
template <class WarpOf, class ImageOf>
NccPatches resampled_patches(const NccPatches& base, const std::vector<Keypoint>& kps, const WarpOf& warp_of,
                             const ImageOf& image_of) {
  NccPatches ps;
  ps.smoothed = base.smoothed;
  ps.radius = base.radius;
  ps.dim = base.dim;
  ps.data.assign(kps.size() * ps.dim, 0.0f);
  ps.valid.assign(kps.size(), 0);
  cv::parallel_for_(cv::Range(0, static_cast<int>(kps.size())), [&](const cv::Range& range) {
    cv::Mat patch;
    for (int i = range.start; i < range.end; ++i)
      ps.valid[i] = sample_patch(image_of(i), kps[i].px.x(), kps[i].px.y(), ps.radius, warp_of(i), patch,
                                 ps.data.data() + static_cast<size_t>(i) * ps.dim);
  });
  return ps;
}

// Grids that step more than a pixel would alias: a keypoint whose grid stretches by s > 1 (its
// largest singular value) is sampled from the image blurred on to 0.8·s px, the smoothing of the
// other image's windows seen at this scale, at the largest of these levels not above s.
constexpr std::array<double, 6> kAntiAliasLevels{1.25, 1.5, 2.0, 2.5, 3.0, 4.0};

}  // namespace

NccPatches warp_ncc_patches(const NccPatches& base, const std::vector<Keypoint>& kps, const Eigen::Matrix2d& warp) {
  NccPatches ps = resampled_patches(
      base, kps, [&](int) -> const Eigen::Matrix2d& { return warp; },
      [&](int) -> const cv::Mat& { return base.smoothed; });
  ps.warp = warp;
  return ps;
}

NccPatches warp_ncc_templates(const NccPatches& base, const std::vector<Keypoint>& kps,
                              const std::vector<Eigen::Matrix2d>& warps) {
  CV_Assert(warps.size() == kps.size());
  std::vector<int> level(kps.size(), -1);
  std::array<cv::Mat, kAntiAliasLevels.size()> blurred;
  for (size_t i = 0; i < kps.size(); ++i) {
    const double stretch = Eigen::JacobiSVD<Eigen::Matrix2d>(warps[i]).singularValues().x();
    for (size_t l = 0; l < kAntiAliasLevels.size() && stretch >= kAntiAliasLevels[l]; ++l)
      level[i] = static_cast<int>(l);
    if (level[i] >= 0 && blurred[level[i]].empty()) {
      const double s = kAntiAliasLevels[level[i]];
      cv::GaussianBlur(base.smoothed, blurred[level[i]], cv::Size(0, 0), kSmoothingPx * std::sqrt(s * s - 1.0));
    }
  }
  return resampled_patches(
      base, kps, [&](int i) -> const Eigen::Matrix2d& { return warps[i]; },
      [&](int i) -> const cv::Mat& { return level[i] < 0 ? base.smoothed : blurred[level[i]]; });
}

namespace {

// Points bucketed on a square grid (CSR layout) for window queries.
struct Grid {
  double cell = 1.0;
  int nx = 0, ny = 0;
  std::vector<int> start, items;

  Grid(const std::vector<Keypoint>& kps, const std::vector<char>& valid, int width, int height, double cell_px)
      : cell(cell_px) {
    nx = std::max(1, static_cast<int>(std::ceil(width / cell)));
    ny = std::max(1, static_cast<int>(std::ceil(height / cell)));
    std::vector<int> idx(kps.size(), -1);
    start.assign(nx * ny + 1, 0);
    for (size_t i = 0; i < kps.size(); ++i) {
      if (!valid[i]) continue;
      idx[i] = cell_of(kps[i].px.x(), kps[i].px.y());
      ++start[idx[i] + 1];
    }
    for (int c = 0; c < nx * ny; ++c) start[c + 1] += start[c];
    items.resize(start.back());
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (size_t i = 0; i < kps.size(); ++i)
      if (idx[i] >= 0) items[fill[idx[i]]++] = static_cast<int>(i);
  }
  int clampx(double x) const { return std::clamp(static_cast<int>(std::floor(x / cell)), 0, nx - 1); }
  int clampy(double y) const { return std::clamp(static_cast<int>(std::floor(y / cell)), 0, ny - 1); }
  int cell_of(double x, double y) const { return clampy(y) * nx + clampx(x); }
};

inline float dot(const float* a, const float* b, int n) {
  float s = 0.0f;
  for (int k = 0; k < n; ++k) s += a[k] * b[k];
  return s;
}

// For every point of A, its best `K` partners in B within the window (score ≥ threshold) centred
// at centre(x) and admitted by admit(x, y) (x in A, y in B), written to out[i*K ...] in
// decreasing score, count[i] of them.
template <class Centre, class Admit>
void best_partners(const std::vector<Keypoint>& ka, const PatchSet& pa, const std::vector<Keypoint>& kb,
                   const PatchSet& pb, const Grid& gb, double hw, double hh, float threshold, int K,
                   const Centre& centre_of, const Admit& admit, std::vector<PutativeMatch>* out, std::vector<int>* count) {
  const int n = static_cast<int>(ka.size());
  out->assign(static_cast<size_t>(n) * K, PutativeMatch{});
  count->assign(n, 0);
  cv::parallel_for_(cv::Range(0, n), [&](const cv::Range& range) {
    for (int i = range.start; i < range.end; ++i) {
      if (!pa.valid[i]) continue;
      const Eigen::Vector2d centre = centre_of(ka[i].px);
      const double x = centre.x(), y = centre.y();
      PutativeMatch* best = out->data() + static_cast<size_t>(i) * K;
      int nb = 0;
      const float* a = pa.row(i);
      for (int cy = gb.clampy(y - hh); cy <= gb.clampy(y + hh); ++cy)
        for (int cx = gb.clampx(x - hw); cx <= gb.clampx(x + hw); ++cx) {
          const int c = cy * gb.nx + cx;
          for (int t = gb.start[c]; t < gb.start[c + 1]; ++t) {
            const int j = gb.items[t];
            if (std::abs(kb[j].px.x() - x) > hw || std::abs(kb[j].px.y() - y) > hh) continue;
            const float s = dot(a, pb.row(j), pa.dim);
            if (s < threshold || (nb == K && s <= best[K - 1].score)) continue;
            if (!admit(ka[i].px, kb[j].px)) continue;
            // Insert into the sorted top-K list.
            int pos = nb < K ? nb++ : K - 1;
            while (pos > 0 && best[pos - 1].score < s) {
              best[pos] = best[pos - 1];
              --pos;
            }
            best[pos] = PutativeMatch{i, j, s};
          }
        }
      (*count)[i] = nb;
    }
  }, 8);
}

// The sub-pixel position in image 2 whose neighbourhood best matches image 1's patch (see
// NccOptions): inverse-compositional Lucas–Kanade for a translation (Baker & Matthews 2004)
// on the zero-mean unit-norm patches, so brightness and contrast changes do not pull it.
// The template's gradients come from image 1's patch itself (central differences, so the
// (2r−1)² interior is compared). A parabola through the scores at ±1 px, the usual peak
// fit, is biased towards whole pixels (0.1–0.2 px); it remains the start and the fallback
// where the alignment does not converge within 1.5 px of the image-2 point.
void refine_matches(const PatchSet& p2, const std::vector<Keypoint>& k2, const PatchSet& p1, int r,
                    std::vector<PutativeMatch>* matches) {
  const cv::Mat& f2 = p2.smoothed;
  const Eigen::Matrix2d& warp = p2.warp;
  const int side = 2 * r + 1;
  cv::parallel_for_(cv::Range(0, static_cast<int>(matches->size())), [&](const cv::Range& range) {
    std::vector<float> buf(p1.dim), gx(p1.dim), gy(p1.dim);
    cv::Mat patch;
    for (int k = range.start; k < range.end; ++k) {
      PutativeMatch& m = (*matches)[k];
      const double x = k2[m.i2].px.x(), y = k2[m.i2].px.y();
      const float* t = p1.row(m.i1);
      auto score = [&](double dx, double dy) {
        return sample_patch(f2, x + dx, y + dy, r, warp, patch, buf.data()) ? dot(t, buf.data(), p1.dim) : -2.0f;
      };
      const float c = m.score, xm = score(-1, 0), xp = score(1, 0), ym = score(0, -1), yp = score(0, 1);
      auto peak = [](float lo, float mid, float hi) {  // vertex of the parabola, when it is a maximum
        const float curv = lo - 2 * mid + hi;
        if (!(curv < 0) || lo < -1.5f || hi < -1.5f) return 0.0f;
        return std::clamp(0.5f * (lo - hi) / curv, -1.0f, 1.0f);
      };
      m.dx2 = peak(xm, c, xp);
      m.dy2 = peak(ym, c, yp);

      // Gauss–Newton matrix of the template's interior gradients.
      double a = 0, b = 0, d = 0;
      for (int v = 1; v + 1 < side; ++v)
        for (int u = 1; u + 1 < side; ++u) {
          const int q = v * side + u;
          gx[q] = 0.5f * (t[q + 1] - t[q - 1]);
          gy[q] = 0.5f * (t[q + side] - t[q - side]);
          a += gx[q] * gx[q];
          b += gx[q] * gy[q];
          d += gy[q] * gy[q];
        }
      const double det = a * d - b * b;
      if (!(det > 1e-6 * (a + d) * (a + d))) continue;  // an edge or flat: no 2D position
      double ox = m.dx2, oy = m.dy2;
      bool converged = false;
      for (int it = 0; it < 10; ++it) {
        if (!sample_patch(f2, x + ox, y + oy, r, warp, patch, buf.data())) break;
        double ex = 0, ey = 0;  // Gᵀ(I₂ − T) over the interior
        for (int v = 1; v + 1 < side; ++v)
          for (int u = 1; u + 1 < side; ++u) {
            const int q = v * side + u;
            const double e = buf[q] - t[q];
            ex += gx[q] * e;
            ey += gy[q] * e;
          }
        const double sx = (d * ex - b * ey) / det, sy = (a * ey - b * ex) / det;
        // T(u + Δ) = I₂(o + W u) means T(u) = I₂(o − W Δ + W u): Δ is in the template's
        // (image 1's) pixels, the warp W takes it to image 2's.
        ox -= warp(0, 0) * sx + warp(0, 1) * sy;
        oy -= warp(1, 0) * sx + warp(1, 1) * sy;
        if (!(std::abs(ox) <= 1.5 && std::abs(oy) <= 1.5)) break;
        if (sx * sx + sy * sy < 1e-6) {
          converged = true;
          break;
        }
      }
      if (converged) {
        m.dx2 = static_cast<float>(ox);
        m.dy2 = static_cast<float>(oy);
      }
    }
  });
}

}  // namespace

std::vector<PutativeMatch> match_ncc(const cv::Mat& grey1, const std::vector<Keypoint>& k1, const cv::Mat& grey2,
                                     const std::vector<Keypoint>& k2, const NccOptions& o) {
  CV_Assert(grey1.type() == CV_8UC1 && grey2.type() == CV_8UC1);
  if (k1.empty() || k2.empty()) return {};
  return match_ncc_prepared(prepare_ncc(grey1, k1, o.patch_radius), k1, prepare_ncc(grey2, k2, o.patch_radius), k2, o);
}

std::vector<PutativeMatch> match_ncc_prepared(const NccPatches& p1, const std::vector<Keypoint>& k1,
                                              const NccPatches& p2, const std::vector<Keypoint>& k2,
                                              const NccOptions& o) {
  CV_Assert(p1.radius == o.patch_radius && p2.radius == o.patch_radius);
  std::vector<PutativeMatch> result;
  if (k1.empty() || k2.empty()) return result;
  const cv::Mat& f2 = p2.smoothed;
  const int cols1 = p1.smoothed.cols, rows1 = p1.smoothed.rows;
  const int ww = o.window_width > 0 ? o.window_width : default_ncc_window(cols1, rows1);
  const int wh = o.window_height > 0 ? o.window_height : ww;
  const double hw = 0.5 * ww, hh = 0.5 * wh;
  const double cell = std::max(16.0, 0.5 * std::max(ww, wh));
  const Grid g2(k2, p2.valid, f2.cols, f2.rows, cell);
  const int K = o.mutual ? 1 : std::max(1, o.max_candidates);
  std::vector<PutativeMatch> fwd;
  std::vector<int> nfwd;
  auto admit_all = [](const Eigen::Vector2d&, const Eigen::Vector2d&) { return true; };
  auto centre = [&](const std::optional<MotionField>& motion) {
    return [&motion](const Eigen::Vector2d& x) { return motion ? motion->predict(x) : x; };
  };
  best_partners(k1, p1, k2, p2, g2, hw, hh, o.threshold, K, centre(o.motion), admit_all, &fwd, &nfwd);

  if (o.mutual) {
    const Grid g1(k1, p1.valid, cols1, rows1, cell);
    std::vector<PutativeMatch> bwd;
    std::vector<int> nbwd;
    const std::optional<MotionField> back = o.motion ? std::optional<MotionField>(o.motion->inverse()) : std::nullopt;
    best_partners(k2, p2, k1, p1, g1, hw, hh, o.threshold, 1, centre(back), admit_all, &bwd, &nbwd);
    for (size_t i = 0; i < k1.size(); ++i) {
      if (!nfwd[i]) continue;
      const PutativeMatch& m = fwd[i];
      if (nbwd[m.i2] && bwd[m.i2].i2 == static_cast<int>(i)) result.push_back(m);
    }
  } else {
    for (size_t i = 0; i < k1.size(); ++i)
      for (int c = 0; c < nfwd[i]; ++c) {
        const PutativeMatch& m = fwd[i * K + c];
        if (c > 0 && m.score < fwd[i * K].score - o.candidate_margin) break;
        result.push_back(m);
      }
  }
  if (o.refine_subpixel) refine_matches(p2, k2, p1, o.patch_radius, &result);
  return result;
}

std::vector<PutativeMatch> match_ncc_guided(const NccPatches& p1, const std::vector<Keypoint>& k1,
                                            const NccPatches& p2, const std::vector<Keypoint>& k2, const NccOptions& o,
                                            const std::function<Eigen::Vector2d(const Eigen::Vector2d&)>& predict,
                                            const std::function<bool(const Eigen::Vector2d&, const Eigen::Vector2d&)>& admissible) {
  CV_Assert(p1.radius == o.patch_radius && p2.radius == o.patch_radius);
  std::vector<PutativeMatch> result;
  if (k1.empty() || k2.empty()) return result;
  const int cols1 = p1.smoothed.cols, rows1 = p1.smoothed.rows;
  const int ww = o.window_width > 0 ? o.window_width : default_ncc_window(cols1, rows1);
  const int wh = o.window_height > 0 ? o.window_height : ww;
  const double hw = 0.5 * ww, hh = 0.5 * wh;
  const Grid g2(k2, p2.valid, p2.smoothed.cols, p2.smoothed.rows, std::max(16.0, 0.5 * std::max(ww, wh)));
  std::vector<PutativeMatch> fwd;
  std::vector<int> nfwd;
  best_partners(k1, p1, k2, p2, g2, hw, hh, o.threshold, 1, predict, admissible, &fwd, &nfwd);
  // One match per image-2 point: the best-correlating of the image-1 points that chose it.
  std::vector<int> owner(k2.size(), -1);
  for (size_t i = 0; i < k1.size(); ++i) {
    if (!nfwd[i]) continue;
    int& w = owner[fwd[i].i2];
    if (w < 0 || fwd[w].score < fwd[i].score) w = static_cast<int>(i);
  }
  for (size_t i = 0; i < k1.size(); ++i)
    if (nfwd[i] && owner[fwd[i].i2] == static_cast<int>(i)) result.push_back(fwd[i]);
  if (o.refine_subpixel) refine_matches(p2, k2, p1, o.patch_radius, &result);
  return result;
}

}  // namespace radmatch
