// writePng: 8-bit RGB through libpng's simplified API (no setjmp/longjmp in
// our code). Pixels are the premultiplied RGBA composited over black
// (Image::toRgb8).
#include <png.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "vol2/io.h"

namespace vol2 {

namespace {

// What PNG can hold of `image`; the reason otherwise.
std::string unfitForPng(const Image& image) {
  if (image.width <= 0 || image.height <= 0)
    return "cannot write an empty image (" + std::to_string(image.width) + "x" + std::to_string(image.height) + ")";
  if (image.rgba.size() != std::size_t(image.width) * std::size_t(image.height))
    return "image has the wrong number of pixels";
  if (image.width > 1000000 || image.height > 1000000) return "image too large for PNG";
  return {};
}

}  // namespace

std::string encodePng(const Image& image) {
  if (std::string why = unfitForPng(image); !why.empty()) throw std::invalid_argument(why);
  std::vector<std::uint8_t> rgb = image.toRgb8(glm::vec3(0));
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  png.width = png_uint_32(image.width);
  png.height = png_uint_32(image.height);
  png.format = PNG_FORMAT_RGB;
  png_alloc_size_t size = 0;
  // the first call measures, the second writes
  if (!png_image_write_to_memory(&png, nullptr, &size, 0, rgb.data(), png_int_32(image.width * 3), nullptr))
    throw std::runtime_error(std::string("PNG encoding failed: ") + png.message);
  std::string out(size, '\0');
  bool ok = png_image_write_to_memory(&png, out.data(), &size, 0, rgb.data(), png_int_32(image.width * 3), nullptr);
  std::string message = png.message;
  png_image_free(&png);
  if (!ok) throw std::runtime_error("PNG encoding failed: " + message);
  out.resize(size);
  return out;
}

void writePng(const Image& image, const std::string& path) {
  if (std::string why = unfitForPng(image); !why.empty()) throw InputError(path, why);
  std::string bytes;
  try {
    bytes = encodePng(image);
  } catch (const std::runtime_error& e) {
    throw InputError(path, std::string("cannot write PNG: ") + e.what());
  }
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw InputError(path, std::string("cannot write: ") + std::strerror(errno));
  bool written = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  bool closed = std::fclose(f) == 0;
  if (!written || !closed) {
    std::remove(path.c_str());
    throw InputError(path, "cannot write PNG: " + std::string(std::strerror(errno)));
  }
}

}  // namespace vol2
