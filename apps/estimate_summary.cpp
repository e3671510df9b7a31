// The text summary of a two-view estimate that estimate and pair print.
#include <cstdio>
#include <ostream>

#include "cli_common.h"

namespace radmatch::cli {

void print_summary(std::ostream& out, const TwoViewEstimate& rep, int n_matches, double total_ms) {
  char line[512];
  std::snprintf(line, sizeof line, "%d correspondences, distortion %s%s\n", n_matches,
                distortion_mode_name(rep.distortion), rep.sampling == Sampling::Prosac ? ", PROSAC sampling" : "");
  out << line;
  if (!rep.cameras_evidence.empty())
    out << (rep.rig ? "two cameras by " : "one camera by ") << rep.cameras_evidence << "\n";
  if (rep.rig && rep.distortion == DistortionMode::Shared)
    out << "rig: two cameras, one lambda assumed for both lenses (--distortion separate measures each)\n";
  for (const auto& [kind, m] : rep.models) {
    const char* name = rep.kind_name(kind);
    std::snprintf(line, sizeof line, "%s: %d inliers (%.1f%%), lambda1 %.5f lambda2 %.5f, rms %.3f px", name,
                  m.inliers, n_matches ? 100.0 * m.inliers / n_matches : 0.0, m.lambda1, m.lambda2, m.rms_px);
    out << line;
    if (m.rms_px_initial) {
      std::snprintf(line, sizeof line, " (%.3f px before refinement)", *m.rms_px_initial);
      out << line;
    }
    out << ", solver " << m.solver << ", " << m.iterations << " iterations\n";
    if (const auto& s = m.lambda_certainty.sigma; s && m.lambda_certainty.determined) {
      std::snprintf(line, sizeof line, "%s: lambda sigma %.2g %.2g", name, s->x(), s->y());
      out << line;
      const auto& c = m.lambda_certainty.sigma_center;
      const auto& f = m.lambda_certainty.sigma_misfit;
      const bool misfit = f && f->maxCoeff() > 0.0;
      if (c || misfit) {
        out << " (of which";
        if (c) {
          std::snprintf(line, sizeof line, " the distortion centre%s %.2g", m.lambda_certainty.sigma_center_images ? "s" : "",
                        c->maxCoeff());
          out << line;
        }
        if (misfit) {
          std::snprintf(line, sizeof line, "%s the model's misfit %.2g", c ? "," : "", f->maxCoeff());
          out << line;
        }
        out << ")";
      }
      out << "\n";
    }
    if (!m.lambda_certainty.determined)
      out << name << ": lambda not determined (" << m.lambda_certainty.reason << ")\n";
    if (const size_t n = m.influential_indices.size(); n > 0)
      out << name << ": " << n << (n == 1 ? " match" : " matches")
          << " within the threshold left out of the fit (" << (n == 1 ? "it" : "each")
          << " alone moved lambda by more than its sigma)\n";
    if (const auto& e = m.essential) {
      std::snprintf(line, sizeof line,
                    "%s: rotation %.3f deg, t (%.4f, %.4f, %.4f), baseline azimuth %.2f deg elevation %.2f deg\n", name,
                    e->rotation_deg, e->t.x(), e->t.y(), e->t.z(), e->azimuth_deg, e->elevation_deg);
      out << line;
    }
  }
  if (rep.seed_score) {
    std::snprintf(line, sizeof line, "seed score %.3f (H inliers / %s inliers)\n", *rep.seed_score,
                  rep.kind_name(ModelKind::F));
    out << line;
  }
  if (rep.selection) out << "selected " << rep.kind_name(rep.selection->kind) << ": " << rep.selection->reason << "\n";
  if (const auto& sm = rep.second_motion) {
    if (const auto& h = sm->model) {
      std::snprintf(line, sizeof line, "second motion: H with %d inliers of the %d unexplained matches, lambda %.5f", h->inliers,
                    sm->remaining, h->lambda1);
      out << line;
      if (const auto& s = h->lambda_certainty.sigma; s && h->lambda_certainty.determined) {
        std::snprintf(line, sizeof line, ", sigma %.2g: the lens's lambda\n", s->x());
        out << line;
      } else
        out << ", not determined (" << h->lambda_certainty.reason << ")\n";
    } else
      out << "second motion: none among the " << sm->remaining << " unexplained matches (" << sm->failure << ")\n";
  }
  if (!rep.found) out << "no model: " << rep.failure << "\n";
  std::snprintf(line, sizeof line, "time %.1f ms\n", total_ms);
  out << line;
}

}  // namespace radmatch::cli
