#pragma once
// Frames for the wire: JPEG (libturbojpeg) while the view moves, a
// high-quality JPEG once converged, PNG (libpng) for saving the image.
#include <string>

#include "vol2/image.h"

namespace vol2::server {

// quality 1..100; chroma is subsampled below 90 (fast, small), kept above.
std::string encodeJpeg(const Image& image, int quality);
std::string encodePng(const Image& image);

}  // namespace vol2::server
