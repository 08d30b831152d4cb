#pragma once
// Frames for the wire: JPEG (libturbojpeg) while the view moves, a
// high-quality JPEG once converged (PNG for saving the image: vol2::encodePng).
#include <string>

#include "vol2/image.h"

namespace vol2::server {

// quality 1..100; chroma is subsampled below 90 (fast, small), kept above.
std::string encodeJpeg(const Image& image, int quality);

}  // namespace vol2::server
