#include "imaging/exif.h"

#include <algorithm>
#include <cmath>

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

// The TIFF structure that is the body of an Exif APP1 segment.
struct Tiff {
  const unsigned char* t = nullptr;
  size_t n = 0;
  bool big = false;

  // The SHORT or LONG value of `tag` in the IFD at offset `ifd`, if present.
  std::optional<unsigned long> value(unsigned long ifd, unsigned tag) const {
    if (ifd + 2 > n) return std::nullopt;
    const unsigned count = read16(t + ifd, big);
    for (unsigned k = 0; k < count; ++k) {
      const unsigned long e = ifd + 2 + 12ul * k;
      if (e + 12 > n) return std::nullopt;
      if (read16(t + e, big) != tag) continue;
      const unsigned type = read16(t + e + 2, big);
      if (type == 3) return read16(t + e + 8, big);  // SHORT
      if (type == 4) return read32(t + e + 8, big);  // LONG
      return std::nullopt;
    }
    return std::nullopt;
  }
  // The ASCII value of `tag` in the IFD at offset `ifd` (inline up to 4 bytes, else at its
  // offset), trailing NULs and spaces removed; empty when absent or malformed.
  std::string ascii(unsigned long ifd, unsigned tag) const {
    if (ifd + 2 > n) return {};
    const unsigned count = read16(t + ifd, big);
    for (unsigned k = 0; k < count; ++k) {
      const unsigned long e = ifd + 2 + 12ul * k;
      if (e + 12 > n) return {};
      if (read16(t + e, big) != tag) continue;
      if (read16(t + e + 2, big) != 2) return {};  // not ASCII
      const unsigned long len = read32(t + e + 4, big);
      const unsigned long at = len <= 4 ? e + 8 : read32(t + e + 8, big);
      if (len > 256 || at + len > n) return {};
      std::string v(reinterpret_cast<const char*>(t + at), len);
      while (!v.empty() && (v.back() == '\0' || v.back() == ' ')) v.pop_back();
      return v;
    }
    return {};
  }
  unsigned long ifd0() const { return read32(t + 4, big); }
};

// The Exif APP1 segment's TIFF body of a JPEG, if any.
std::optional<Tiff> exif_tiff(const unsigned char* d, size_t n) {
  if (!imaging::is_jpeg_data({d, n})) return std::nullopt;
  size_t pos = 2;
  // Walk the marker segments before the image data (SOS, FF DA).
  while (pos + 4 <= n && d[pos] == 0xFF) {
    const unsigned marker = d[pos + 1];
    if (marker == 0xDA || marker == 0xD9) break;
    const size_t len = read16(d + pos + 2, true);
    if (len < 2 || pos + 2 + len > n) break;
    const unsigned char* body = d + pos + 4;
    if (marker == 0xE1 && len >= 16 && std::equal(body, body + 6, "Exif\0\0")) {
      Tiff tiff{body + 6, len - 8, false};
      if (body[6] == 'M' && body[7] == 'M') tiff.big = true;
      else if (!(body[6] == 'I' && body[7] == 'I')) return std::nullopt;
      if (read16(tiff.t + 2, tiff.big) != 42) return std::nullopt;
      return tiff;
    }
    pos += 2 + len;
  }
  return std::nullopt;
}

}  // namespace

int exif_orientation(const unsigned char* d, size_t n) {
  const std::optional<Tiff> tiff = exif_tiff(d, n);
  if (!tiff) return 1;
  const std::optional<unsigned long> v = tiff->value(tiff->ifd0(), 0x0112);  // Orientation
  return v && *v >= 1 && *v <= 8 ? static_cast<int>(*v) : 1;
}

std::optional<double> exif_focal_35mm(const unsigned char* d, size_t n) {
  const std::optional<Tiff> tiff = exif_tiff(d, n);
  if (!tiff) return std::nullopt;
  const std::optional<unsigned long> sub = tiff->value(tiff->ifd0(), 0x8769);  // the Exif sub-IFD
  if (!sub) return std::nullopt;
  const std::optional<unsigned long> f = tiff->value(*sub, 0xA405);  // FocalLengthIn35mmFilm
  if (!f || *f == 0) return std::nullopt;
  return static_cast<double>(*f);
}

std::string ExifCamera::name() const {
  std::string s = make;
  if (!model.empty()) s += (s.empty() ? "" : " ") + model;
  if (!serial.empty()) s += (s.empty() ? "#" : " #") + serial;
  return s;
}

std::optional<ExifCamera> exif_camera(const unsigned char* d, size_t n) {
  const std::optional<Tiff> tiff = exif_tiff(d, n);
  if (!tiff) return std::nullopt;
  ExifCamera c;
  c.make = tiff->ascii(tiff->ifd0(), 0x010F);
  c.model = tiff->ascii(tiff->ifd0(), 0x0110);
  if (const auto sub = tiff->value(tiff->ifd0(), 0x8769)) c.serial = tiff->ascii(*sub, 0xA431);  // BodySerialNumber
  if (c.make.empty() && c.model.empty() && c.serial.empty()) return std::nullopt;
  return c;
}

std::optional<bool> exif_two_cameras(const ExifCamera& a, const ExifCamera& b) {
  if (!a.serial.empty() && !b.serial.empty()) return a.serial != b.serial || a.make != b.make || a.model != b.model;
  if (a.make != b.make || a.model != b.model) return true;
  return std::nullopt;
}

double focal_px_from_35mm(double focal_35mm, int width, int height) {
  return focal_35mm * std::hypot(static_cast<double>(width), static_cast<double>(height)) / std::hypot(36.0, 24.0);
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
