#include "cli_common.h"

#include <cstdio>

namespace radmatch::cli {

bool parse_size(const std::string& text, int& width, int& height) {
  char x = 0;
  char rest = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &width, &x, &height, &rest) != 3) return false;
  return (x == 'x' || x == 'X') && width > 0 && height > 0;
}

CLI::Validator size_validator() {
  return CLI::Validator(
      [](std::string& text) {
        int w = 0, h = 0;
        return parse_size(text, w, h) ? std::string() : "expected WIDTHxHEIGHT, e.g. 1000x750, got '" + text + "'";
      },
      "WxH");
}

}  // namespace radmatch::cli
