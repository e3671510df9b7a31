// `radmatch rank`: the seed score (Kukelova et al. 2015 §5.2.2) of many image pairs, ranked
// for structure-from-motion initialisation. For every pair: F with distortion on all matches
// (loose threshold), then H with λ1, λ2 among the F inliers; the score is H inliers / F
// inliers, low for a pair with 3D structure (a good seed), near 1 for a plane or a rotation.
// Features are computed once per image (ImageFeatures) and shared by all its pairs.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "cli_common.h"
#include "imaging/image_file.h"
#include "io/atomic_file.h"
#include "io/errors.h"
#include "pipeline/pair_pipeline.h"
#include "progress.h"
#include "report/report.h"

namespace radmatch::cli {

namespace {

namespace fs = std::filesystem;

// One image, loaded and described on first use by whichever pair needs it first.
struct ImageSlot {
  std::string path;
  std::once_flag once;
  std::unique_ptr<ImageFeatures> features;
  std::string error;
  double load_ms = 0.0;
};

struct PairResult {
  int i = 0, j = 0;  // image indices
  bool scored = false;
  double score = NAN, lambda1 = NAN, lambda2 = NAN;
  int f_inliers = 0, h_inliers = 0;
  std::string error;
  nlohmann::json report;
};

// A folder's images (by extension, hidden names skipped), sorted by name; a file as given.
std::vector<std::string> expand_inputs(const std::vector<std::string>& inputs) {
  std::vector<std::string> out;
  for (const auto& in : inputs) {
    std::error_code ec;
    if (fs::is_directory(in, ec)) {
      std::vector<std::string> files;
      for (const auto& e : fs::directory_iterator(in, ec)) {
        const std::string name = e.path().filename().string();
        std::error_code fe;
        if (name.empty() || name[0] == '.' || !e.is_regular_file(fe) || !imaging::image_format_for(e.path())) continue;
        files.push_back((fs::path(in) / name).string());
      }
      if (ec) throw IoError(in + ": cannot list the folder: " + ec.message());
      std::sort(files.begin(), files.end());
      out.insert(out.end(), files.begin(), files.end());
    } else {
      out.push_back(in);
    }
  }
  return out;
}

// Two paths a line (tab-separated if the line has a tab, else whitespace); # comments.
std::vector<std::pair<std::string, std::string>> read_pairs_file(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw InputError(path + ": cannot open the pairs file");
  std::vector<std::pair<std::string, std::string>> pairs;
  std::string line;
  int n = 0;
  while (std::getline(f, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    std::vector<std::string> parts;
    if (line.find('\t') != std::string::npos) {
      std::stringstream ss(line);
      std::string p;
      while (std::getline(ss, p, '\t'))
        if (!p.empty()) parts.push_back(p);
    } else {
      std::stringstream ss(line);
      std::string p;
      while (ss >> p) parts.push_back(p);
    }
    if (parts.size() != 2)
      throw InputError(path + ":" + std::to_string(n) + ": expected two image paths, got " + std::to_string(parts.size()) +
                       " fields");
    pairs.emplace_back(parts[0], parts[1]);
  }
  if (f.bad()) throw IoError(path + ": read error");
  return pairs;
}

std::string fmt(double v, const char* f) {
  if (!std::isfinite(v)) return "nan";
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

}  // namespace

void add_rank_command(CLI::App& app, Action& run) {
  auto* cmd = app.add_subcommand("rank", "Rank image pairs by seed score (H inliers / F inliers) for SfM initialisation");
  struct Options {
    std::vector<std::string> inputs;
    std::string pairs_file, json, cache_dir, matcher = "auto", distortion = "separate", lambda_range = "-2,1",
                                  lambda_selection = "ransac";
    int window = 0, top = 0, min_inliers = 50, jobs = 0;
    bool header = false, pinhole = false, no_refine = false, no_feature_cache = false, timing = false;
    double f_threshold = 10.0, h_threshold = 3.0;
    PairOptions pair;
  };
  auto opt = std::make_shared<Options>();
  cmd->add_option("IMAGES", opt->inputs, "Images and/or folders of images (every pair, or --window)");
  cmd->add_option("--pairs", opt->pairs_file, "File with two image paths a line (like COLMAP's pair lists)");
  cmd->add_option("--window", opt->window, "Only pairs at most K apart in the sorted input order (video)")
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--f-threshold", opt->f_threshold, "F inlier threshold in pixels (loose)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--h-threshold", opt->h_threshold, "H inlier threshold in pixels")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_flag("--pinhole", opt->pinhole, "Score with F7/H4 (no distortion in the models), for comparison");
  cmd->add_option("--distortion", opt->distortion, "separate | shared (λ per image or one for both)")
      ->check(CLI::IsMember({"separate", "shared"}))
      ->capture_default_str();
  cmd->add_option("--min-inliers", opt->min_inliers, "Pairs with fewer F inliers rank after all the others")
      ->check(CLI::Range(0, 100000000))
      ->capture_default_str();
  cmd->add_option("--top", opt->top, "Print only the best K pairs")->check(CLI::Range(1, 100000000));
  cmd->add_flag("--header", opt->header, "Print the column names first");
  cmd->add_option("--json", opt->json, "Write the full reports (an array, in ranking order) to FILE");
  cmd->add_option("--jobs,-j", opt->jobs, "Pairs worked on in parallel (default: the number of cores)")
      ->check(CLI::Range(1, 1024));
  cmd->add_flag("--no-feature-cache", opt->no_feature_cache,
                "Detect features afresh for every pair (slower; for measuring the cache)");
  cmd->add_option("--cache", opt->cache_dir,
                  "Also keep features on disk in DIR (created if missing), reused by later runs on the same files");
  cmd->add_flag("--timing", opt->timing, "Print the time split (features, pairs) on stderr");
  cmd->add_option("--matcher", opt->matcher, "ncc | sift | auto, as in `radmatch pair`")
      ->check(CLI::IsMember({"ncc", "sift", "auto"}))
      ->capture_default_str();
  cmd->add_option("--ncc-threshold", opt->pair.ncc.threshold, "Minimum normalised cross-correlation")
      ->check(CLI::Range(-1.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--max-points", opt->pair.harris.max_points, "Cap on Harris corners per image")
      ->check(CLI::Range(10, 100000))
      ->capture_default_str();
  cmd->add_option("--max-features", opt->pair.sift.max_features, "Cap on SIFT features per image (0: all)")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();
  cmd->add_option("--ratio", opt->pair.sift.ratio, "SIFT ratio test")->check(CLI::Range(0.1, 1.0))->capture_default_str();
  cmd->add_option("--confidence", opt->pair.estimate.ransac.confidence, "RANSAC confidence")
      ->check(CLI::Range(0.5, 0.999999))
      ->capture_default_str();
  cmd->add_option("--max-iterations", opt->pair.estimate.ransac.max_iterations, "RANSAC iteration cap")
      ->check(CLI::Range(1, 10000000))
      ->capture_default_str();
  cmd->add_option("--seed", opt->pair.estimate.ransac.seed, "Random seed (the same for every pair)")->capture_default_str();
  cmd->add_option("--lambda-selection", opt->lambda_selection, "ransac | voting")
      ->check(CLI::IsMember({"ransac", "voting"}))
      ->capture_default_str();
  cmd->add_option("--lambda-range", opt->lambda_range, "Plausible λ range MIN,MAX (normalised units)")->capture_default_str();
  cmd->add_flag("--no-refine", opt->no_refine, "Skip the LM refinement");

  run = [opt]() -> int {
    // Options → PairOptions (the estimate through the shared helper).
    EstimateCliOptions ec;
    ec.est = opt->pair.estimate;
    ec.model = "FH";
    ec.distortion = opt->pinhole ? "none" : opt->distortion;
    ec.lambda_selection = opt->lambda_selection;
    ec.lambda_range = opt->lambda_range;
    ec.no_refine = opt->no_refine;
    PairOptions po = opt->pair;
    po.estimate = to_estimate_options(ec);
    po.estimate.threshold.f_px = opt->f_threshold;
    po.estimate.threshold.h_px = opt->h_threshold;
    // A pair with fewer matches than --min-inliers cannot rank among the seeds: not estimated.
    po.estimate.min_correspondences = opt->min_inliers;
    po.estimate.ransac.f_min_inliers_of_interest = opt->min_inliers;
    po.matcher = opt->matcher == "ncc" ? MatcherKind::Ncc : opt->matcher == "sift" ? MatcherKind::Sift : MatcherKind::Auto;

    // The images and the pairs.
    if (!opt->pairs_file.empty() && (!opt->inputs.empty() || opt->window))
      throw InputError("--pairs: give either a pairs file or images (with --window), not both");
    std::vector<std::unique_ptr<ImageSlot>> slots;
    std::map<std::string, int> index;
    auto slot_of = [&](const std::string& p) {
      auto [it, fresh] = index.emplace(p, static_cast<int>(slots.size()));
      if (fresh) {
        slots.push_back(std::make_unique<ImageSlot>());
        slots.back()->path = p;
      }
      return it->second;
    };
    std::vector<std::pair<int, int>> pairs;
    if (!opt->pairs_file.empty()) {
      for (const auto& [a, b] : read_pairs_file(opt->pairs_file)) pairs.emplace_back(slot_of(a), slot_of(b));
    } else {
      const std::vector<std::string> images = expand_inputs(opt->inputs);
      if (images.size() < 2) throw InputError("rank: needs at least two images (or --pairs FILE)");
      for (const auto& p : images) slot_of(p);
      const int n = static_cast<int>(images.size());
      for (int i = 0; i < n; ++i)
        for (int j = i + 1; j < n && (!opt->window || j - i <= opt->window); ++j)
          pairs.emplace_back(slot_of(images[i]), slot_of(images[j]));
    }
    if (pairs.empty()) throw InputError(opt->pairs_file + ": no pairs");
    if (!opt->cache_dir.empty() && opt->no_feature_cache)
      throw InputError("--cache: cannot be combined with --no-feature-cache");
    std::unique_ptr<FeatureDiskCache> disk_cache;
    if (!opt->cache_dir.empty()) disk_cache = std::make_unique<FeatureDiskCache>(opt->cache_dir);
    if (!opt->json.empty()) {
      std::error_code e;
      for (const auto& s : slots)
        if (fs::exists(opt->json, e) && fs::equivalent(opt->json, s->path, e))
          throw InputError("--json " + opt->json + ": would overwrite an input");
    }

    auto features_of = [&](ImageSlot& s) -> const ImageFeatures* {
      std::call_once(s.once, [&] {
        const auto t0 = std::chrono::steady_clock::now();
        try {
          LoadedImage im = load_image(s.path);
          im.colour.release();  // only the grey image is worked on; many images stay in memory
          s.features = std::make_unique<ImageFeatures>(std::move(im), po, disk_cache.get());
        } catch (const std::exception& e) {
          s.error = e.what();
        }
        s.load_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      });
      if (!s.error.empty()) throw InputError(s.error);
      return s.features.get();
    };

    // The pairs, in parallel.
    std::vector<PairResult> results(pairs.size());
    ProgressBar progress("rank");
    std::atomic<int> next{0}, finished{0};
    std::mutex pair_ms_mutex;
    double pair_ms = 0.0, pair_feature_ms = 0.0;
    auto work = [&] {
      for (int k; (k = next++) < static_cast<int>(pairs.size());) {
        PairResult& r = results[k];
        r.i = pairs[k].first;
        r.j = pairs[k].second;
        const auto t0 = std::chrono::steady_clock::now();
        double feature_wait_ms = 0.0;  // this pair's time in feature detection (or waiting for it)
        try {
          std::error_code e1, e2;
          const std::string& p1 = slots[r.i]->path;
          const std::string& p2 = slots[r.j]->path;
          if (r.i == r.j || (fs::exists(p1, e1) && fs::exists(p2, e2) && fs::equivalent(p1, p2, e1)))
            throw InputError(p1 + " and " + p2 + ": the same file twice, there is no motion to estimate");
          PairOutcome out;
          if (opt->no_feature_cache) {
            const auto d0 = std::chrono::steady_clock::now();
            LoadedImage im1 = load_image(p1), im2 = load_image(p2);
            feature_wait_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - d0).count();
            out = match_pair(im1, im2, po);
          } else {
            const ImageFeatures* a = features_of(*slots[r.i]);
            const ImageFeatures* b = features_of(*slots[r.j]);
            out = match_pair(*a, *b, po);
          }
          feature_wait_ms += out.result.detect_ms;
          for (const auto& a : out.abandoned) feature_wait_ms += a.detect_ms;
          const TwoViewEstimate& rep = out.estimate();
          const auto f = rep.models.find(ModelKind::F);
          if (f == rep.models.end()) {
            r.error = p1 + " and " + p2 + ": no F: " + out.result.estimate.failure;
          } else {
            r.scored = true;
            r.f_inliers = f->second.inliers;
            const auto h = rep.models.find(ModelKind::H);
            r.h_inliers = h == rep.models.end() ? 0 : h->second.inliers;
            r.score = rep.seed_score.value_or(r.f_inliers ? static_cast<double>(r.h_inliers) / r.f_inliers : NAN);
            r.scored = std::isfinite(r.score);
            r.lambda1 = f->second.lambda1;
            r.lambda2 = f->second.lambda2;
          }
          r.report = pair_report_json(out, ReportContext("rank"));
        } catch (const std::exception& e) {
          r.error = e.what();
        }
        if (!r.error.empty()) {
          r.scored = false;
          r.report = {{"command", "rank"}, {"images", {slots[r.i]->path, slots[r.j]->path}}, {"error", r.error}};
          progress.print_line("radmatch: rank: " + r.error);
        }
        {
          std::lock_guard lock(pair_ms_mutex);
          pair_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
          pair_feature_ms += feature_wait_ms;
        }
        progress.update(++finished, static_cast<int>(pairs.size()));
      }
    };
    const auto wall0 = std::chrono::steady_clock::now();
    const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    const int jobs = std::min(opt->jobs > 0 ? opt->jobs : cores, static_cast<int>(pairs.size()));
    std::vector<std::thread> pool;
    for (int t = 1; t < jobs; ++t) pool.emplace_back(work);
    work();
    for (auto& t : pool) t.join();
    progress.finish();
    const double wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - wall0).count();

    // The ranking: scored pairs with enough F inliers by increasing score, then the other
    // scored pairs, then the failures; ties by more F inliers, then input order.
    std::vector<int> order(results.size());
    for (size_t k = 0; k < order.size(); ++k) order[k] = static_cast<int>(k);
    auto tier = [&](const PairResult& r) { return !r.scored ? 2 : r.f_inliers >= opt->min_inliers ? 0 : 1; };
    std::stable_sort(order.begin(), order.end(), [&](int x, int y) {
      const PairResult &a = results[x], &b = results[y];
      if (tier(a) != tier(b)) return tier(a) < tier(b);
      if (a.scored && a.score != b.score) return a.score < b.score;
      return a.f_inliers > b.f_inliers;
    });
    if (opt->top > 0 && static_cast<int>(order.size()) > opt->top) order.resize(opt->top);

    std::string text;
    if (opt->header) text += "score\tf_inliers\th_inliers\tlambda1\tlambda2\timage1\timage2\n";
    nlohmann::json reports = nlohmann::json::array();
    for (int k : order) {
      const PairResult& r = results[k];
      text += fmt(r.score, "%.4f") + "\t" + std::to_string(r.f_inliers) + "\t" + std::to_string(r.h_inliers) + "\t" +
              fmt(r.lambda1, "%.5f") + "\t" + fmt(r.lambda2, "%.5f") + "\t" + slots[r.i]->path + "\t" +
              slots[r.j]->path + "\n";
      reports.push_back(r.report);
    }
    if (!opt->json.empty()) write_file_atomically(opt->json, reports.dump(2) + "\n");
    std::cout << text << std::flush;

    if (opt->timing) {
      double feature_ms = 0.0, load_ms = 0.0;
      int disk_hits = 0;
      for (const auto& s : slots) {
        if (s->features) {
          feature_ms += s->features->detect_ms();
          disk_hits += s->features->disk_hits();
        }
        load_ms += s->load_ms;
      }
      char line[512];
      std::snprintf(line, sizeof line,
                    "timing: %zu images, %zu pairs, %d jobs: wall %.1f ms; decode %.1f ms; features %.1f ms (%d "
                    "sets read from the disk cache); pairs %.1f ms, of which %.1f ms decoding, detecting or "
                    "waiting for features and %.1f ms matching and estimating (times summed over jobs)\n",
                    slots.size(), pairs.size(), jobs, wall_ms, load_ms, feature_ms, disk_hits, pair_ms, pair_feature_ms,
                    pair_ms - pair_feature_ms);
      std::cerr << line;
    }
    const bool any = std::any_of(results.begin(), results.end(), [](const PairResult& r) { return r.scored; });
    return any ? kOk : kNoModel;
  };
}

}  // namespace radmatch::cli
