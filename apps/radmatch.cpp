#include <CLI/CLI.hpp>
#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{"radmatch: two-view matching with radial distortion"};
  app.set_version_flag("--version", RADMATCH_VERSION);
  CLI11_PARSE(app, argc, argv);
  return 0;
}
