// calibrate on rendered sequences of one camera (data-synth/sequence.h, λ −0.3, 640×480): a
// forward-moving camera (λ within 0.01 on ≥ 95 %, where the two-view pair of the first and last
// frames is not determined), a turning one, and a static one (not determined on ≥ 95 %). Per
// sequence: λ, σ, determined, error, focal, time; and `pair`'s λ on the first and last frames.
// A measurement: exits 0 whatever the numbers.
//   usage: calibrate_synthetic [SEEDS=10] [FRAMES=14]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "data-synth/sequence.h"
#include "features/image_io.h"
#include "pipeline/calibrate.h"
#include "pipeline/pair_pipeline.h"

using namespace radmatch;

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 10;
  const int frames = argc > 2 ? std::atoi(argv[2]) : 14;
  const struct {
    const char* name;
    synth::SequenceMotion motion;
  } kinds[] = {{"forward", synth::SequenceMotion::Forward},
               {"turn", synth::SequenceMotion::Turn},
               {"static", synth::SequenceMotion::Static}};
  const auto root = std::filesystem::temp_directory_path() / "radmatch-calibrate-synthetic";
  for (const auto& kind : kinds) {
    int within = 0, determined = 0, determined_within = 0, pair_determined = 0, n = 0;
    for (int seed = 1; seed <= seeds; ++seed) {
      synth::SequenceParams p;
      p.motion = kind.motion;
      p.frames = kind.motion == synth::SequenceMotion::Static ? 8 : frames;
      p.step = 0.04 + 0.005 * (seed % 5);
      p.turn_deg = 0.8 + 0.1 * (seed % 4);
      p.seed = static_cast<uint64_t>(seed);
      const auto seq = synth::render_sequence(p);
      const auto dir = root / (std::string(kind.name) + "-" + std::to_string(seed));
      std::filesystem::remove_all(dir);
      synth::write_sequence(dir.string(), p, seq);

      CalibrateOptions o;
      o.pair.estimate.ransac.seed = 1;
      const auto t0 = std::chrono::steady_clock::now();
      const CalibrateResult r = calibrate(dir.string(), o);
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      PairOptions po;
      po.estimate.ransac.seed = 1;
      const PairOutcome pr = match_pair(image_from_mat(seq.frames.front(), "first"), image_from_mat(seq.frames.back(), "last"), po);
      const auto lens = pr.found() ? pr.estimate().lens_lambda() : std::nullopt;
      const double err = std::abs(r.lambda - p.lambda);
      ++n;
      within += r.found && err <= 0.01;
      determined += r.lambda_determined;
      determined_within += r.lambda_determined && err <= 0.01;
      pair_determined += lens.has_value();
      std::printf("%-8s seed %2d: %s lambda %.4f +- %.4f %s, error %.4f, focal %.1f px (truth %.1f), %.1f s; pair: %s\n",
                  kind.name, seed, r.found ? "" : "(no calibration)", r.lambda, r.lambda_sigma.value_or(NAN),
                  r.lambda_determined ? "determined" : ("not determined: " + (r.found ? r.reason : r.failure)).c_str(), err,
                  r.focal_px, p.focal_n * 320.0, s,
                  lens ? ("lambda " + std::to_string(lens->lambda.x()) + " determined").c_str() : "not determined");
      std::fflush(stdout);
    }
    std::printf("%s: within 0.01 %d of %d, determined %d (of them within 0.01: %d), pair determined %d\n\n", kind.name,
                within, n, determined, determined_within, pair_determined);
  }
  return 0;
}
