#include "imaging/exif.h"

#include <algorithm>

#include "imaging/codecs.h"

namespace radmatch {

namespace {

unsigned read16(const unsigned char* p, bool big_endian) {
  return big_endian ? (p[0] << 8) | p[1] : (p[1] << 8) | p[0];
}
unsigned long read32(const unsigned char* p, bool big_endian) {
  return big_endian ? (static_cast<unsigned long>(p[0]) << 24) | (p[1] << 16) | (p[2] << 8) | p[3]
                    : (static_cast<unsigned long>(p[3]) << 24) | (p[2] << 16) | (p[1] << 8) | p[0];
}

// Orientation from a TIFF structure (the body of an Exif APP1 segment).
int tiff_orientation(const unsigned char* t, size_t n) {
  if (n < 8) return 1;
  bool big;
  if (t[0] == 'I' && t[1] == 'I') big = false;
  else if (t[0] == 'M' && t[1] == 'M') big = true;
  else return 1;
  if (read16(t + 2, big) != 42) return 1;
  const unsigned long ifd = read32(t + 4, big);
  if (ifd + 2 > n) return 1;
  const unsigned count = read16(t + ifd, big);
  for (unsigned k = 0; k < count; ++k) {
    const unsigned long e = ifd + 2 + 12ul * k;
    if (e + 12 > n) return 1;
    if (read16(t + e, big) == 0x0112 && read16(t + e + 2, big) == 3) {  // Orientation, SHORT
      const unsigned v = read16(t + e + 8, big);
      return v >= 1 && v <= 8 ? static_cast<int>(v) : 1;
    }
  }
  return 1;
}

}  // namespace

int exif_orientation(const unsigned char* d, size_t n) {
  if (!imaging::is_jpeg_data({d, n})) return 1;
  size_t pos = 2;
  // Walk the marker segments before the image data (SOS, FF DA).
  while (pos + 4 <= n && d[pos] == 0xFF) {
    const unsigned marker = d[pos + 1];
    if (marker == 0xDA || marker == 0xD9) break;
    const size_t len = read16(d + pos + 2, true);
    if (len < 2 || pos + 2 + len > n) break;
    const unsigned char* body = d + pos + 4;
    if (marker == 0xE1 && len >= 8 && std::equal(body, body + 6, "Exif\0\0")) return tiff_orientation(body + 6, len - 8);
    pos += 2 + len;
  }
  return 1;
}

void apply_exif_orientation(int orientation, cv::Mat* image) {
  cv::Mat& im = *image;
  switch (orientation) {
    case 2: cv::flip(im, im, 1); break;   // mirrored horizontally
    case 3: cv::flip(im, im, -1); break;  // rotated 180°
    case 4: cv::flip(im, im, 0); break;   // mirrored vertically
    case 5: cv::transpose(im, im); break;
    case 6:  // rotated 90° clockwise to be upright
      cv::transpose(im, im);
      cv::flip(im, im, 1);
      break;
    case 7:
      cv::transpose(im, im);
      cv::flip(im, im, -1);
      break;
    case 8:  // rotated 90° counter-clockwise to be upright
      cv::transpose(im, im);
      cv::flip(im, im, 0);
      break;
    default: break;
  }
}

}  // namespace radmatch
