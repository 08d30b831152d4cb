#pragma once
// A perspective pinhole camera in world coordinates, with ParaView's fields so
// that a view made in ParaView or VTK means the same here. The frustum may be
// off-axis (stereo, head tracking): `windowCenter` shifts the image window in
// units of its half-size, as VTK's vtkCamera::SetWindowCenter does.
#include <string>

#include <glm/glm.hpp>

#include "vol2/volume.h"

namespace vol2 {

struct Ray {
  glm::dvec3 origin;
  glm::dvec3 direction;  // unit length
};

// The rays of one image size for one camera, with the basis worked out once.
struct PixelRays {
  glm::dvec3 eye, forward, right, up;
  double halfW, halfH, cx, cy;  // the window on the plane one unit in front of the eye
  int width, height;
  Ray ray(double x, double y) const {
    double u = cx + (2.0 * x / width - 1.0) * halfW;
    double v = cy + (1.0 - 2.0 * y / height) * halfH;
    return {eye, glm::normalize(forward + u * right + v * up)};
  }
  // The image point (x, y) whose ray passes through `world`, and z, its
  // distance along the view direction (not positive: at or behind the eye).
  glm::dvec3 project(const glm::dvec3& world) const {
    const glm::dvec3 d = world - eye;
    const double z = glm::dot(d, forward);
    const double u = glm::dot(d, right) / z, v = glm::dot(d, up) / z;
    return {((u - cx) / halfW + 1.0) * 0.5 * width, (1.0 - (v - cy) / halfH) * 0.5 * height, z};
  }
};

struct Camera {
  glm::dvec3 position{0, -1, 0};
  glm::dvec3 focalPoint{0, 0, 0};
  glm::dvec3 viewUp{0, 0, 1};
  double viewAngle = 30.0;           // vertical field of view, degrees
  glm::dvec2 windowCenter{0.0, 0.0};  // off-axis shift of the window

  // The default view of a volume: looking along +y at its centre, z up, the
  // bounding box filling `fill` of the view height (as the VTK peer does it),
  // then orbited by azimuth/elevation (degrees) and moved in by `zoom`.
  static Camera fit(const Volume& v, double azimuth = 0, double elevation = 0,
                    double zoom = 1, double fill = 0.8);

  void azimuth(double degrees);    // orbit about the view-up axis through the focal point
  void elevation(double degrees);  // orbit about the right axis through the focal point
  void dolly(double factor);       // factor > 1 moves towards the focal point
  void orthogonalizeViewUp();

  glm::dvec3 forward() const;  // unit, towards the focal point
  glm::dvec3 right() const;    // unit
  glm::dvec3 up() const;       // unit, orthogonal to forward

  // The ray through image point (x, y) in pixels of a width x height image;
  // (0,0) is the top-left corner of the top-left pixel, so pixel centres are
  // at half-integers.
  Ray ray(double x, double y, int width, int height) const { return rays(width, height).ray(x, y); }
  PixelRays rays(int width, int height) const;
  // Where a world point lands in the image (pixels, as in ray()); z is the
  // distance along the view direction (negative: behind the eye).
  glm::dvec3 project(const glm::dvec3& world, int width, int height) const;

  std::string toJson() const;
  static Camera fromJson(const std::string& text, const std::string& sourceName);
};

Camera readCamera(const std::string& path);
void writeCamera(const Camera& camera, const std::string& path);

}  // namespace vol2
