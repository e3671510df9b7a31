#include "cli_common.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <limits>

#include "imaging/camera_calibration.h"
#include "io/errors.h"

namespace radmatch::cli {

bool parse_size(const std::string& text, int& width, int& height) {
  // Digits only, at most 7 of them a side: no sign, no overflow.
  const size_t x = text.find_first_of("xX");
  if (x == std::string::npos) return false;
  const std::string w = text.substr(0, x), h = text.substr(x + 1);
  auto digits = [](const std::string& s) {
    return !s.empty() && s.size() <= 7 && s.find_first_not_of("0123456789") == std::string::npos;
  };
  if (!digits(w) || !digits(h)) return false;
  width = std::stoi(w);
  height = std::stoi(h);
  return width > 0 && height > 0 && width <= kMaxImageSide && height <= kMaxImageSide;
}

CLI::Validator finite_range(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (end == text.c_str() || *end != '\0' || !std::isfinite(v) || v < lo || v > hi) {
          char why[128];
          std::snprintf(why, sizeof why, "expected a number in [%g, %g], got '", lo, hi);
          return why + text + "'";
        }
        return {};
      },
      "FLOAT");
}

namespace {

// Decimal digits with an optional leading '-', parsed exactly; false on anything else, on
// overflow, and on a leading 0 before more digits (CLI11 would read 010 as octal 8).
template <class Int>
bool parse_integer(const std::string& text, Int* value) {
  const char* begin = text.c_str();
  const char* end = begin + text.size();
  if (begin == end || (*begin != '-' && (*begin < '0' || *begin > '9'))) return false;
  const char* digits = *begin == '-' ? begin + 1 : begin;
  if (end - digits > 1 && *digits == '0') return false;
  const auto [at, error] = std::from_chars(begin, end, *value);
  return error == std::errc() && at == end;
}

CLI::Validator integer_validator(std::function<bool(const std::string&)> in_range, const std::string& range) {
  return CLI::Validator(
      [in_range, range](std::string& text) -> std::string {
        return in_range(text) ? std::string() : "expected an integer in " + range + ", got '" + text + "'";
      },
      "INT");
}

}  // namespace

CLI::Validator integer_range(long long lo, long long hi) {
  return integer_validator(
      [lo, hi](const std::string& text) {
        long long v = 0;
        return parse_integer(text, &v) && v >= lo && v <= hi;
      },
      "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

CLI::Validator unsigned_64() {
  return integer_validator(
      [](const std::string& text) {
        unsigned long long v = 0;
        return !text.empty() && text[0] != '-' && parse_integer(text, &v);
      },
      "[0, " + std::to_string(std::numeric_limits<unsigned long long>::max()) + "]");
}

CLI::Validator point_validator() {
  return CLI::Validator(
      [](std::string& text) {
        Eigen::Vector2d p;
        return parse_point(text, &p) ? std::string() : "expected X,Y in pixels (finite numbers), got '" + text + "'";
      },
      "X,Y");
}

// "FROM:TO", "FROM:" or ":TO" (frame numbers, 0-based, TO inclusive).
bool parse_frames(const std::string& text, FrameSelection* s) {
  const auto colon = text.find(':');
  if (colon == std::string::npos) return false;
  const auto number = [](const std::string& t, int* out) {
    if (t.empty() || t.size() > 9 || t.find_first_not_of("0123456789") != std::string::npos) return false;
    *out = std::stoi(t);
    return true;
  };
  const std::string a = text.substr(0, colon), b = text.substr(colon + 1);
  if (!a.empty() && !number(a, &s->from)) return false;
  if (!b.empty()) {
    int to = 0;
    if (!number(b, &to)) return false;
    s->to = to;
  }
  return !(a.empty() && b.empty());
}

GivenCenter parse_given_center(const std::string& text) {
  GivenCenter g;
  if (parse_point(text, &g.center)) return g;
  if (!std::filesystem::is_regular_file(text))
    throw InputError("'" + text + "' is neither X,Y in pixels nor a calibration file");
  const imaging::CameraCalibration c = imaging::read_camera_calibration(text);
  g.center = c.principal_point;
  g.size = c.size;
  return g;
}

CLI::Validator center_validator() {
  return CLI::Validator(
      [](std::string& text) {
        try {
          parse_given_center(text);
          return std::string();
        } catch (const InputError& e) {
          return std::string(e.what());
        }
      },
      "X,Y|FILE");
}

void CenterFlags::add_to(CLI::App* cmd) {
  cmd->add_option("--center1", center1,
                  "Distortion centre of image 1: X,Y in pixels, or a calibration file whose principal point it is "
                  "(OpenCV camera_matrix, Kalibr/EuRoC intrinsics, COLMAP cameras.txt). Default: the image centre; "
                  "given, it is taken as exact in lambda's sigma")
      ->check(center_validator());
  cmd->add_option("--center2", center2, "Distortion centre of image 2: X,Y or a calibration file (default: the image centre)")
      ->check(center_validator());
}

void CenterFlags::apply(EstimateOptions* options) const {
  for (int i = 0; i < 2; ++i) {
    const std::string& text = i == 0 ? center1 : center2;
    if (text.empty()) continue;
    const GivenCenter g = parse_given_center(text);  // checked at parsing
    options->centers[i] = g.center;
    options->center_sizes[i] = g.size;
  }
}

bool parse_point(const std::string& text, Eigen::Vector2d* point) {
  double x = 0, y = 0;
  char rest = 0;
  if (std::sscanf(text.c_str(), "%lf,%lf%c", &x, &y, &rest) != 2 || !std::isfinite(x) || !std::isfinite(y))
    return false;
  *point = {x, y};
  return true;
}

CLI::Validator size_validator() {
  return CLI::Validator(
      [](std::string& text) {
        int w = 0, h = 0;
        return parse_size(text, w, h) ? std::string() : "expected WIDTHxHEIGHT, e.g. 1000x750, got '" + text + "'";
      },
      "WxH");
}

void add_feature_caps(CLI::App* cmd, PairOptions* pair) {
  cmd->add_option("--max-points", pair->harris.max_points, "Cap on Harris corners per image")
      ->check(integer_range(10, 100000))
      ->capture_default_str();
  cmd->add_option("--max-features", pair->sift.max_features, "Cap on SIFT features per image (0: all)")
      ->check(integer_range(0, 1000000))
      ->capture_default_str();
}

}  // namespace radmatch::cli
