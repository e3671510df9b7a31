// `radmatch estimate` end to end: the report on a synthetic scene, bad input, no model.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <fstream>
#include <iomanip>
#include <random>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "data-synth/synth.h"
#include "support/run.h"

using radmatch::testing::make_temp_dir;
using radmatch::testing::read_text;
using radmatch::testing::run_radmatch;

namespace {

class CliEstimate : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = make_temp_dir(); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const std::string path = dir_ + "/" + name;
    std::ofstream(path) << text;
    return path;
  }
  std::string dir_;
};

}  // namespace

TEST_F(CliEstimate, ReportsTheModelAndInlierRowsSkippingComments) {
  radmatch::synth::SceneParams p;
  p.scene = radmatch::synth::SceneType::General;
  p.lambda1 = p.lambda2 = -0.3;
  p.noise_px = 0.3;
  p.outlier_fraction = 0.3;
  p.n = 200;
  p.seed = 4;
  const auto scene = radmatch::synth::generate(p);
  std::ostringstream text;
  text << "# a header comment\n\n";
  radmatch::synth::write_matches(text, scene);
  const std::string path = write("m.txt", text.str());
  const auto r = run_radmatch("estimate '" + path + "' --size1 1000x1000 --size2 1000x1000 --model F --json - --seed 3");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("report_version"), 1);
  EXPECT_EQ(j.at("command"), "estimate");
  const auto& F = j.at("models").at("F");
  EXPECT_EQ(F.at("solver"), "f7l_sampled");  // the default generator of F with shared λ
  EXPECT_NEAR(F.at("lambda").at(0).get<double>(), -0.3, 0.01);
  EXPECT_DOUBLE_EQ(F.at("lambda_px").at(0).get<double>(), F.at("lambda").at(0).get<double>() / (500.0 * 500.0));
  // inlier_indices are rows of MATCHES (comments and blank lines not counted): they must be
  // the synthetic inliers.
  int true_inliers = 0;
  for (int i : F.at("inlier_indices")) true_inliers += scene.matches.at(i).inlier;
  EXPECT_GE(true_inliers, 136);  // of 140
  EXPECT_LE(F.at("inliers").get<int>() - true_inliers, 3);
  EXPECT_EQ(F.at("inliers").get<int>(), static_cast<int>(F.at("inlier_indices").size()));
  EXPECT_EQ(j.at("matches").size(), 200u);
  EXPECT_TRUE(j.at("timing_ms").contains("total"));
  EXPECT_EQ(j.at("images").at(0).at("scale"), 500.0);
  // Deterministic for a seed.
  const auto again = run_radmatch("estimate '" + path + "' --size1 1000x1000 --size2 1000x1000 --model F --json - --seed 3");
  auto a = nlohmann::json::parse(again.out), b = j;
  a.erase("timing_ms");
  b.erase("timing_ms");
  EXPECT_EQ(a, b);
}

// Points just outside the image (within 2 px: 1-based coordinates, refinement past the edge)
// are estimated on; farther ones are dropped with one warning line and listed in the report;
// --strict refuses the first point outside.
TEST_F(CliEstimate, PointsOutsideTheImageNearTheBorderKeptFartherDropped) {
  radmatch::synth::SceneParams p;
  p.scene = radmatch::synth::SceneType::Plane;
  p.lambda1 = p.lambda2 = -0.2;
  p.noise_px = 0.3;
  p.n = 100;
  p.seed = 2;
  const auto scene = radmatch::synth::generate(p);
  std::ostringstream text;
  radmatch::synth::write_matches(text, scene);
  // write_matches writes two comment lines first: data rows are lines 3..102.
  text << "-1.2 500 500 500\n"   // line 103: 0.7 px past the border of image 1
       << "500 500 1004 500\n";  // line 104: 4.5 px past the border of image 2
  const std::string path = write("border.txt", text.str());
  const std::string args = " --size1 1000x1000 --size2 1000x1000 --model H --seed 1";
  auto r = run_radmatch("estimate '" + path + "'" + args + " --json -");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // (--json -: the summary goes to stderr too, after the one warning line.)
  EXPECT_EQ(r.err.find("warning"), r.err.rfind("warning")) << r.err;
  EXPECT_NE(r.err.find("1 correspondence with a point more than 2 px outside its image dropped (first: line 104"),
            std::string::npos)
      << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("dropped_lines"), nlohmann::json::array({104}));
  EXPECT_EQ(j.at("matches").size(), 101u);
  EXPECT_NEAR(j.at("models").at("H").at("lambda").at(0).get<double>(), -0.2, 0.02);
  r = run_radmatch("estimate '" + path + "'" + args + " --strict");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("border.txt:103: point (-1.2, 500) is outside image 1"), std::string::npos) << r.err;
}

TEST_F(CliEstimate, BadInputExitsTwoNamingTheFile) {
  std::string rows;
  for (int i = 0; i < 20; ++i) rows += std::to_string(10 + i) + " 20 30 " + std::to_string(40 + 2 * i) + "\n";
  const std::string good = write("good.txt", rows);
  const std::string cases[][2] = {
      {dir_ + "/missing.txt", "--size1 100x100 --size2 100x100"},
      {write("few.txt", "1 2 3 4\n5 6 7 8\n"), "--size1 100x100 --size2 100x100"},
      {write("word.txt", rows + "1 2 x 4\n"), "--size1 100x100 --size2 100x100"},
      {write("nan.txt", rows + "1 nan 3 4\n"), "--size1 100x100 --size2 100x100"},
      {write("short.txt", rows + "1 2 3\n"), "--size1 100x100 --size2 100x100"},
      {good, "--size1 100x100 --size2 50x50 --strict"},  // x2 up to 78: outside image 2
      {good, "--size1 100x100"},                // no size for image 2
      {good, "--size1 100x100 --size2 100x100 --solver nope"},
  };
  for (const auto& c : cases) {
    const auto r = run_radmatch("estimate '" + c[0] + "' " + c[1]);
    EXPECT_EQ(r.exit_code, 2) << c[0] << " " << c[1] << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  EXPECT_NE(run_radmatch("estimate '" + dir_ + "/word.txt' --size1 100x100 --size2 100x100").err.find("word.txt:21"),
            std::string::npos);
}

// --image1/--image2 read the sizes from the files' headers: the report is the one --size1/
// --size2 give; a truncated image is refused naming it.
TEST_F(CliEstimate, ImageSizesReadFromTheFilesAsGiven) {
  std::string rows;
  for (int i = 0; i < 20; ++i) rows += std::to_string(10 + 7 * i) + " 20 30 " + std::to_string(40 + 9 * i) + "\n";
  const std::string m = write("m.txt", rows);
  const std::string a = dir_ + "/a.jpg", b = dir_ + "/b.png";
  ASSERT_TRUE(cv::imwrite(a, cv::Mat(241, 320, CV_8UC3, cv::Scalar(10, 200, 30))));
  ASSERT_TRUE(cv::imwrite(b, cv::Mat(300, 277, CV_8UC1, cv::Scalar(90))));
  const auto files = run_radmatch("estimate " + m + " --image1 " + a + " --image2 " + b + " --json " + dir_ + "/f.json");
  const auto sizes = run_radmatch("estimate " + m + " --size1 320x241 --size2 277x300 --json " + dir_ + "/s.json");
  ASSERT_EQ(files.exit_code, sizes.exit_code) << files.err;
  const auto f = nlohmann::json::parse(read_text(dir_ + "/f.json")), s = nlohmann::json::parse(read_text(dir_ + "/s.json"));
  for (int k = 0; k < 2; ++k)
    for (const char* key : {"width", "height", "center", "scale"}) EXPECT_EQ(f["images"][k][key], s["images"][k][key]);
  EXPECT_EQ(f["models"], s["models"]);
  EXPECT_EQ(f["images"][0]["width"], 320);
  EXPECT_EQ(f["images"][1]["height"], 300);
  std::string bytes = read_text(a);
  std::ofstream(dir_ + "/cut.jpg", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  const auto cut = run_radmatch("estimate " + m + " --image1 " + dir_ + "/cut.jpg --image2 " + b);
  EXPECT_EQ(cut.exit_code, 2);
  EXPECT_NE(cut.err.find("cut.jpg: truncated JPEG"), std::string::npos) << cut.err;
}

TEST_F(CliEstimate, NoModelExitsOneWithTheReasonInTheReport) {
  // Points in general position with no geometry between them: no homography explains more
  // than its own sample.
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(0.0, 99.0);
  std::ostringstream rows;
  for (int i = 0; i < 40; ++i) rows << u(rng) << " " << u(rng) << " " << u(rng) << " " << u(rng) << "\n";
  const std::string path = write("random.txt", rows.str());
  const std::string json = dir_ + "/r.json";
  const auto r = run_radmatch("estimate '" + path + "' --size1 100x100 --size2 100x100 --model H --threshold 0.5 --json '" + json + "'");
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  const auto j = nlohmann::json::parse(read_text(json));
  EXPECT_FALSE(j.at("models").contains("H"));
  EXPECT_FALSE(j.at("error").get<std::string>().empty());
}

// --score-column K: column K of MATCHES is a match quality, RANSAC samples by PROSAC in its
// order and the report says so; without it, uniform sampling. A row without the column or
// with a non-finite score is refused, naming the file and line (exit 2), as is a column
// among x1 y1 x2 y2.
TEST_F(CliEstimate, ScoreColumnSamplesByProsacAndRefusesABadScore) {
  radmatch::synth::SceneParams p;
  p.scene = radmatch::synth::SceneType::Plane;
  p.lambda1 = p.lambda2 = -0.2;
  p.noise_px = 0.3;
  p.outlier_fraction = 0.7;
  p.n = 300;
  p.seed = 9;
  const auto scene = radmatch::synth::generate(p);
  std::mt19937_64 rng(2);
  std::normal_distribution<double> g(0.0, 0.2);
  std::ostringstream text;
  text << "# x1 y1 x2 y2 ignored score\n" << std::setprecision(17);
  for (const auto& c : scene.matches)
    text << c.x1.x() << ' ' << c.x1.y() << ' ' << c.x2.x() << ' ' << c.x2.y() << " x " << (c.inlier ? 0.6 : 0.4) + g(rng)
         << '\n';
  const std::string path = write("scored.txt", text.str());
  const std::string args = " --size1 1000x1000 --size2 1000x1000 --model H --json - --seed 1";
  const auto r = run_radmatch("estimate '" + path + "'" + args + " --score-column 6");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("sampling"), "prosac");
  int true_inliers = 0;
  for (int i : j.at("models").at("H").at("inlier_indices")) true_inliers += scene.matches.at(i).inlier;
  EXPECT_GE(true_inliers, 85);  // of 90
  EXPECT_NE(r.err.find("PROSAC sampling"), std::string::npos) << r.err;
  const auto u = run_radmatch("estimate '" + path + "'" + args);
  ASSERT_EQ(u.exit_code, 0) << u.err;
  EXPECT_EQ(nlohmann::json::parse(u.out).at("sampling"), "uniform");

  const std::string missing = write("missing.txt", "1 2 3 4 x 0.5\n5 6 7 8 x\n");
  const auto m = run_radmatch("estimate '" + missing + "'" + args + " --score-column 6");
  EXPECT_EQ(m.exit_code, 2);
  EXPECT_NE(m.err.find(missing + ":2: no score in column 6"), std::string::npos) << m.err;
  EXPECT_EQ(std::count(m.err.begin(), m.err.end(), '\n'), 1) << m.err;
  const std::string nan = write("nan.txt", "1 2 3 4 0.5\n5 6 7 8 nan\n");
  const auto n = run_radmatch("estimate '" + nan + "'" + args + " --score-column 5");
  EXPECT_EQ(n.exit_code, 2);
  EXPECT_NE(n.err.find(nan + ":2: score in column 5 is not a finite number: 'nan'"), std::string::npos) << n.err;
  const auto word = run_radmatch("estimate '" + missing + "'" + args + " --score-column 5");
  EXPECT_EQ(word.exit_code, 2);
  EXPECT_NE(word.err.find(missing + ":1: score in column 5 is not a finite number: 'x'"), std::string::npos) << word.err;
  EXPECT_EQ(run_radmatch("estimate '" + path + "'" + args + " --score-column 3").exit_code, 2);
}

// The E family: --focal writes E, R, t and λ; a bad focal length or E without one is exit 2.
TEST_F(CliEstimate, FocalLengthEstimatesTheEssentialMatrixWithPose) {
  radmatch::synth::SceneParams p;
  p.scene = radmatch::synth::SceneType::General;
  p.lambda1 = p.lambda2 = -0.2;
  p.noise_px = 0.5;
  p.outlier_fraction = 0.3;
  p.n = 200;
  p.seed = 5;
  const auto scene = radmatch::synth::generate(p);
  std::ostringstream text;
  radmatch::synth::write_matches(text, scene);
  const std::string path = write("m.txt", text.str());
  std::ostringstream focal;  // the synthetic cameras' focal lengths differ
  focal << std::setprecision(17) << scene.truth.focal1_px << " --focal2 " << scene.truth.focal2_px;
  const std::string base = "estimate '" + path + "' --size1 1000x1000 --size2 1000x1000 --seed 2 --json -";
  for (const std::string& model : std::vector<std::string>{"E", "auto"}) {
    const auto r = run_radmatch(base + " --model " + model + " --focal1 " + focal.str());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    ASSERT_TRUE(j.at("models").contains("E")) << model;
    EXPECT_FALSE(j.at("models").contains("F"));
    const auto& E = j.at("models").at("E");
    EXPECT_EQ(E.at("solver"), "e5_sampled_shared");
    EXPECT_NEAR(E.at("lambda").at(0).get<double>(), -0.2, 0.01);
    EXPECT_TRUE(E.at("lambda_sigma").at(0).is_number());
    EXPECT_EQ(E.at("R").size(), 3u);
    EXPECT_EQ(E.at("F").size(), 3u);
    EXPECT_EQ(E.at("focal_px").at(0).get<double>(), scene.truth.focal1_px);
    Eigen::Vector3d t(E.at("t").at(0).get<double>(), E.at("t").at(1).get<double>(), E.at("t").at(2).get<double>());
    EXPECT_NEAR(t.norm(), 1.0, 1e-9);
    EXPECT_GT(t.dot(scene.truth.t.normalized()), std::cos(2.0 * M_PI / 180.0));
    Eigen::Matrix3d R;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) R(a, b) = E.at("R").at(a).at(b).get<double>();
    const double rot_err = std::acos(std::clamp(0.5 * ((R * scene.truth.R.transpose()).trace() - 1.0), -1.0, 1.0));
    EXPECT_LT(rot_err * 180.0 / M_PI, 0.5);
    EXPECT_TRUE(E.at("rotation_deg").is_number());
    EXPECT_TRUE(E.at("translation_direction").at("azimuth_deg").is_number());
    EXPECT_TRUE(j.at("timing_ms").contains("estimate_E"));
    if (model == "auto") {
      EXPECT_EQ(j.at("selected_model"), "E");
    }
  }
  // The text summary names E and its pose.
  const auto s = run_radmatch("estimate '" + path + "' --size1 1000x1000 --size2 1000x1000 --focal 1000");
  ASSERT_EQ(s.exit_code, 0) << s.err;
  EXPECT_NE(s.out.find("E: rotation"), std::string::npos) << s.out;
  // Bad focal lengths and E without them: exit 2, one line naming the option.
  const std::string plain = "estimate '" + path + "' --size1 1000x1000 --size2 1000x1000";
  for (const auto& [args, option] : std::vector<std::pair<std::string, std::string>>{
           {" --focal 0", "--focal"},
           {" --focal -5", "--focal"},
           {" --focal nan", "--focal"},
           {" --focal1 1000 --focal2 0", "--focal2"},
           {" --focal1 1000", "--focal2"},
           {" --model E", "--model"}}) {
    const auto r = run_radmatch(plain + args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.out << r.err;
    EXPECT_NE(r.err.find(option), std::string::npos) << args << ": " << r.err;
  }
}

// `influential_indices`: the matches within the threshold left out of the fit for moving λ by
// more than its σ. Always an array, never among `inlier_indices`, on these two rendered scenes
// (separate λ's, half the matches outliers) the outliers that fell inside the band; the text
// summary says so when there are any.
TEST_F(CliEstimate, ReportsTheInfluentialMatchesLeftOutOfTheFit) {
  size_t listed = 0;
  for (const uint64_t seed : {10u, 12u}) {
    radmatch::synth::SceneParams p;
    p.scene = radmatch::synth::SceneType::General;
    p.lambda1 = -0.2;
    p.lambda2 = -0.4;
    p.noise_px = 0.5;
    p.outlier_fraction = 0.5;
    p.n = 500;
    p.seed = seed;
    const auto scene = radmatch::synth::generate(p);
    std::ostringstream text;
    radmatch::synth::write_matches(text, scene);
    const std::string path = write(seed == 10 ? "m10.txt" : "m12.txt", text.str());
    std::ostringstream args;
    args << "estimate '" << path << "' --size1 1000x1000 --size2 1000x1000 --model F --distortion separate --seed " << seed
         << " --json '" << dir_ << "/r.json'";
    const auto r = run_radmatch(args.str());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(read_text(dir_ + "/r.json"));
    const auto& F = j.at("models").at("F");
    ASSERT_TRUE(F.at("influential_indices").is_array());
    const std::vector<int> inliers = F.at("inlier_indices").get<std::vector<int>>();
    for (int i : F.at("influential_indices")) {
      ++listed;
      EXPECT_FALSE(std::binary_search(inliers.begin(), inliers.end(), i)) << i;
      EXPECT_FALSE(scene.matches.at(i).inlier) << "seed " << seed << ": match " << i << " is a true inlier";
    }
    EXPECT_EQ(r.out.find("left out of the fit") != std::string::npos, !F.at("influential_indices").empty()) << r.out;
  }
  EXPECT_GE(listed, 1u);
}

// Correspondences that cannot determine a model are no model (exit 1) with the reason, not a
// model that fits them all: all on one line (x1 = y1, x2 = x1 + 2: once an H with 200 inliers
// and rms 0.000 px, exit 0), all within a few pixels of one point, all the same.
TEST_F(CliEstimate, DegenerateCorrespondencesAreNoModelWithTheReason) {
  std::ostringstream line, cluster, same, noisy_line;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const double x = 20 + 2.9 * i;
    line << x << " " << x << " " << x + 2 << " " << x << "\n";
    cluster << 300 + 3 * u(rng) << " " << 200 + 3 * u(rng) << " " << 310 + 3 * u(rng) << " " << 190 + 3 * u(rng) << "\n";
    same << "100 120 104 118\n";
    // Across the line within the noise (±0.5 px), along it the whole image.
    noisy_line << x << " " << 240 + u(rng) - 0.5 << " " << x + 5 << " " << 238 + u(rng) - 0.5 << "\n";
  }
  const std::pair<std::string, std::string> cases[] = {{write("line.txt", line.str()), "on one line in image 1"},
                                                       {write("cluster.txt", cluster.str()), "of one point in image 1"},
                                                       {write("same.txt", same.str()), "of one point in image 1"},
                                                       {write("noisy.txt", noisy_line.str()), "on one line in image 1"}};
  for (const auto& [file, reason] : cases)
    for (const char* model : {"auto", "H", "F"}) {
      const std::string json = dir_ + "/r.json";
      const auto r = run_radmatch("estimate '" + file + "' --size1 640x480 --size2 640x480 --model " + model +
                                  " --json '" + json + "'");
      EXPECT_EQ(r.exit_code, 1) << file << " " << model << "\n" << r.out << r.err;
      EXPECT_NE(r.out.find(reason), std::string::npos) << file << " " << model << "\n" << r.out;
      EXPECT_NE(r.out.find("cannot determine a model"), std::string::npos) << r.out;
      const auto j = nlohmann::json::parse(read_text(json));
      EXPECT_TRUE(j.at("models").empty()) << file << " " << model;
      EXPECT_NE(j.at("error").get<std::string>().find(reason), std::string::npos) << j.at("error");
    }
}

// Too few correspondences for the solver asked for is bad usage (exit 2) naming the solver and
// the count it needs: more than the points that determine its model (f9l: 9, so 10). Seven once
// said only "a minimal sample", nine were "no model" (exit 1).
TEST_F(CliEstimate, TooFewCorrespondencesForTheSolverAreBadUsageNamingIt) {
  const std::string rows = read_text(std::string(RADMATCH_SOURCE_DIR) + "/examples/synthetic-general/matches.txt");
  std::istringstream in(rows);
  std::string l, seven, nine;
  int n = 0;
  while (std::getline(in, l) && n < 9) {
    if (l.empty() || l[0] == '#') continue;
    if (n < 7) seven += l + "\n";
    nine += l + "\n";
    ++n;
  }
  for (const std::string& file : {write("seven.txt", seven), write("nine.txt", nine)}) {
    const auto r = run_radmatch("estimate '" + file + "' --size1 1000x1000 --size2 1000x1000 --solver f9l");
    EXPECT_EQ(r.exit_code, 2) << file << ": " << r.out << r.err;
    EXPECT_NE(r.err.find("solver f9l needs"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("fewer than the 10"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(file), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  // H alone with its 4-point generator: more than the 5 points that determine an H with λ.
  std::string five;
  std::istringstream first(seven);
  for (int k = 0; k < 5 && std::getline(first, l); ++k) five += l + "\n";
  const auto h = run_radmatch("estimate '" + write("five.txt", five) + "' --size1 1000x1000 --size2 1000x1000 --model H");
  EXPECT_EQ(h.exit_code, 2) << h.err;
  EXPECT_NE(h.err.find("fewer than the 6 that H with solver h4l_sampled needs"), std::string::npos) << h.err;
}

// The report says which search gave the pinhole model (EstimateOptions::pinhole_search), and
// --pinhole-search chooses it: USAC by default for --distortion none, radmatch's own for the
// distortion test's pinhole alternative; null when none ran (λ fixed by kernel voting).
TEST_F(CliEstimate, ReportsWhichSearchGaveThePinholeModel) {
  radmatch::synth::SceneParams p;
  p.scene = radmatch::synth::SceneType::Plane;
  p.noise_px = 0.3;
  p.outlier_fraction = 0.3;
  p.n = 200;
  p.seed = 5;
  std::ostringstream text;
  radmatch::synth::write_matches(text, radmatch::synth::generate(p));
  const std::string path = write("m.txt", text.str());
  const std::string base = "estimate '" + path + "' --size1 1000x1000 --size2 1000x1000 --model H --json - --seed 2";
  auto searched = [&](const std::string& flags) {
    const auto r = run_radmatch(base + " " + flags);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return nlohmann::json::parse(r.out).at("models").at("H").at("pinhole_search");
  };
  EXPECT_EQ(searched("--distortion none"), "usac_magsac");
  EXPECT_EQ(searched("--distortion none --pinhole-search radmatch"), "radmatch");
  EXPECT_EQ(searched("--distortion shared"), "radmatch");
  EXPECT_EQ(searched("--distortion shared --pinhole-search usac_magsac"), "usac_magsac");
  EXPECT_TRUE(searched("--distortion shared --lambda-selection voting").is_null());
  EXPECT_NE(run_radmatch(base + " --pinhole-search lmeds").exit_code, 0);
}
