#include "server/image_encoding.h"

#include <png.h>
#include <turbojpeg.h>

#include <cstring>
#include <memory>
#include <stdexcept>

namespace vol2::server {

std::string encodeJpeg(const Image& image, int quality) {
  std::vector<std::uint8_t> rgb = image.toRgb8();
  std::unique_ptr<void, int (*)(tjhandle)> tj(tjInitCompress(), tjDestroy);
  if (!tj) throw std::runtime_error("cannot start the JPEG encoder");
  unsigned char* out = nullptr;
  unsigned long size = 0;
  int subsampling = quality >= 90 ? TJSAMP_444 : TJSAMP_420;
  int rc = tjCompress2(tj.get(), rgb.data(), image.width, image.width * 3, image.height, TJPF_RGB, &out, &size,
                       subsampling, quality, TJFLAG_FASTDCT);
  std::unique_ptr<unsigned char, void (*)(unsigned char*)> owned(out, tjFree);
  if (rc != 0) throw std::runtime_error(std::string("JPEG encoding failed: ") + tjGetErrorStr2(tj.get()));
  return std::string(reinterpret_cast<const char*>(out), size);
}

std::string encodePng(const Image& image) {
  std::vector<std::uint8_t> rgb = image.toRgb8();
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

}  // namespace vol2::server
