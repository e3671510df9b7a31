// Every Nth frame of a video (or folder) as PNGs, read the way `radmatch calibrate` reads it
// (features/frame_source.h), for programs that take a folder of images (COLMAP in
// bench/calibrate_colmap.sh).
//
//   bench_extract_frames INPUT OUT_DIR [EVERY=1]
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "features/frame_source.h"
#include "imaging/codecs.h"
#include "io/atomic_file.h"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: bench_extract_frames INPUT OUT_DIR [EVERY]\n");
    return 2;
  }
  radmatch::FrameSelection sel;
  if (argc > 3) sel.every = std::stoi(argv[3]);
  std::filesystem::create_directories(argv[2]);
  auto source = radmatch::open_frames(argv[1], sel);
  int n = 0;
  while (auto frame = source->next()) {
    char name[32];
    std::snprintf(name, sizeof name, "f%05d.png", source->index());
    std::vector<unsigned char> buf;
    if (!radmatch::imaging::encode_bytes(".png", frame->colour, &buf)) return 3;
    radmatch::write_file_atomically((std::filesystem::path(argv[2]) / name).string(), std::string(buf.begin(), buf.end()));
    ++n;
  }
  std::printf("%d frames (%d failed to decode)\n", n, source->failed_frames());
  return 0;
}
