#pragma once
// Wireframe lines drawn into a finished display-resolution image (paper §5,
// Fig. 3; DESIGN.md R5): antialiased, Z-buffered against the depth of each
// pixel's first surface and against each other, so that a line shows only
// where nothing opaque lies in front of it. The resampler draws them after
// reconstruction and the renderer called directly after casting, with this
// one function, so both paths give the same lines.
//
// - Coverage: a segment is a strip `width` pixels wide (square ends of half
//   the width) box-filtered by the pixel: a pixel's coverage is the overlap of
//   the unit box about its centre with the strip across and along the
//   segment, so edges get intermediate alphas and the coverage summed across
//   the strip equals its width.
// - Depth: the world distance from the eye of the segment's point under the
//   pixel centre, interpolated perspective-correctly; a fragment is kept only
//   where it is nearer than the pixel's depth or the pixel is fully
//   transparent (alpha 0).
// - Segments are clipped to the space in front of the eye (a segment crossing
//   behind the camera draws its visible part) and to the image.
// - Within one line set, overlapping fragments (polyline joints, crossings)
//   take the larger coverage; between sets, the nearer fragment is composited
//   over the farther one. The lines are composited over the image, and where
//   they are at least half opaque the pixel's depth becomes theirs.
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "vol2/camera.h"
#include "vol2/geometry.h"
#include "vol2/image.h"

namespace vol2 {

// rgba: premultiplied, width x height, row 0 at the top; depth: world distance
// from the eye of each pixel's first surface (infinity: none).
void drawLines(std::span<glm::vec4> rgba, std::span<float> depth, int width, int height,
               const Camera& camera, const std::vector<LineSet>& lines);

inline void drawLines(Image& image, const Camera& camera, const std::vector<LineSet>& lines) {
  drawLines(image.rgba, image.depth, image.width, image.height, camera, lines);
}

}  // namespace vol2
