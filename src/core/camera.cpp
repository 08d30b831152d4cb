#include "vol2/camera.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "vol2/error.h"

namespace vol2 {

static glm::dvec3 rotate(const glm::dvec3& v, const glm::dvec3& axis, double degrees) {
  glm::dmat4 r = glm::rotate(glm::dmat4(1.0), glm::radians(degrees), glm::normalize(axis));
  return glm::dvec3(r * glm::dvec4(v, 0.0));
}

glm::dvec3 Camera::forward() const { return glm::normalize(focalPoint - position); }
glm::dvec3 Camera::right() const { return glm::normalize(glm::cross(forward(), viewUp)); }
glm::dvec3 Camera::up() const { return glm::cross(right(), forward()); }

void Camera::orthogonalizeViewUp() { viewUp = up(); }

void Camera::azimuth(double degrees) {
  // as vtkCamera::Azimuth: rotate the position about the view-up through the focal point
  position = focalPoint + rotate(position - focalPoint, viewUp, degrees);
}

void Camera::elevation(double degrees) {
  // as vtkCamera::Elevation: about the axis (focal - position) x view-up, i.e. -right
  glm::dvec3 axis = -right();
  position = focalPoint + rotate(position - focalPoint, axis, degrees);
  orthogonalizeViewUp();
}

void Camera::dolly(double factor) {
  if (!(factor > 0)) return;
  position = focalPoint + (position - focalPoint) / factor;
}

Camera Camera::fit(const Volume& v, double az, double el, double zoom, double fill) {
  auto [lo, hi] = v.worldBounds();
  glm::dvec3 c = (lo + hi) * 0.5;
  double half = 0.5 * std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
  if (!(half > 0)) half = 1;
  Camera cam;
  double dist = half / (fill * std::tan(glm::radians(cam.viewAngle) / 2)) + half;
  cam.focalPoint = c;
  cam.position = c - glm::dvec3(0, dist, 0);
  cam.viewUp = {0, 0, 1};
  if (az != 0) cam.azimuth(az);
  if (el != 0) cam.elevation(el);
  cam.dolly(zoom);
  cam.orthogonalizeViewUp();
  return cam;
}

PixelRays Camera::rays(int width, int height) const {
  PixelRays r;
  r.eye = position;
  r.forward = forward();
  r.right = right();
  r.up = glm::cross(r.right, r.forward);
  r.halfH = std::tan(glm::radians(viewAngle) / 2);
  r.halfW = r.halfH * double(width) / double(height);
  r.cx = windowCenter.x * r.halfW;
  r.cy = windowCenter.y * r.halfH;
  r.width = width;
  r.height = height;
  return r;
}

glm::dvec3 Camera::project(const glm::dvec3& p, int width, int height) const { return rays(width, height).project(p); }

std::string Camera::toJson() const {
  nlohmann::json j;
  j["position"] = {position.x, position.y, position.z};
  j["focal_point"] = {focalPoint.x, focalPoint.y, focalPoint.z};
  j["view_up"] = {viewUp.x, viewUp.y, viewUp.z};
  j["view_angle"] = viewAngle;
  if (windowCenter != glm::dvec2(0)) j["window_center"] = {windowCenter.x, windowCenter.y};
  return j.dump(1);
}

static glm::dvec3 vec3Field(const nlohmann::json& j, const char* key, const std::string& src) {
  if (!j.contains(key)) throw InputError(src, std::string("camera has no \"") + key + "\"");
  const auto& a = j[key];
  if (!a.is_array() || a.size() != 3 || !a[0].is_number() || !a[1].is_number() || !a[2].is_number())
    throw InputError(src, std::string("\"") + key + "\" must be three numbers");
  glm::dvec3 v(a[0].get<double>(), a[1].get<double>(), a[2].get<double>());
  if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
    throw InputError(src, std::string("\"") + key + "\" is not finite");
  return v;
}

Camera Camera::fromJson(const std::string& text, const std::string& src) {
  nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw InputError(src, "not a JSON camera object");
  Camera c;
  c.position = vec3Field(j, "position", src);
  c.focalPoint = vec3Field(j, "focal_point", src);
  c.viewUp = vec3Field(j, "view_up", src);
  if (j.contains("view_angle")) {
    if (!j["view_angle"].is_number()) throw InputError(src, "\"view_angle\" must be a number");
    c.viewAngle = j["view_angle"].get<double>();
  }
  if (!(c.viewAngle > 0 && c.viewAngle < 180))
    throw InputError(src, "\"view_angle\" must be between 0 and 180 degrees");
  if (j.contains("window_center")) {
    const auto& w = j["window_center"];
    if (!w.is_array() || w.size() != 2 || !w[0].is_number() || !w[1].is_number() ||
        !std::isfinite(w[0].get<double>()) || !std::isfinite(w[1].get<double>()))
      throw InputError(src, "\"window_center\" must be two finite numbers");
    c.windowCenter = {w[0].get<double>(), w[1].get<double>()};
  }
  if (glm::length(c.viewUp) == 0) throw InputError(src, "\"view_up\" must not be zero");
  glm::dvec3 f = c.focalPoint - c.position;
  if (glm::length(f) == 0) throw InputError(src, "position and focal_point coincide");
  if (glm::length(glm::cross(f, c.viewUp)) < 1e-12 * glm::length(f) * glm::length(c.viewUp))
    throw InputError(src, "view_up is parallel to the view direction");
  c.orthogonalizeViewUp();
  return c;
}

Camera readCamera(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw InputError(path, "cannot open camera file");
  std::stringstream s;
  s << f.rdbuf();
  return Camera::fromJson(s.str(), path);
}

void writeCamera(const Camera& camera, const std::string& path) {
  std::ofstream f(path);
  if (!f) throw InputError(path, "cannot write camera file");
  f << camera.toJson() << "\n";
}

}  // namespace vol2
