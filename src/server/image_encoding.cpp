#include "server/image_encoding.h"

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

}  // namespace vol2::server
