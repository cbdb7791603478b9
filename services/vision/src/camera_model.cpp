#include "nadine/vision/camera_model.h"

#include <cmath>

namespace nadine::vision {

namespace {
constexpr double kPi = 3.14159265358979323846;
double deg2rad(double d) { return d * kPi / 180.0; }
}  // namespace

CameraModel::CameraModel(const CameraConfig& config, int width, int height)
    : config_(config), width_(width), height_(height) {
  cx_ = width / 2.0;
  cy_ = height / 2.0;
  fx_ = (width / 2.0) / std::tan(deg2rad(config.hfov_deg) / 2.0);
  fy_ = config.vfov_deg > 0 ? (height / 2.0) / std::tan(deg2rad(config.vfov_deg) / 2.0) : fx_;
}

float CameraModel::bearing_of(float u) const { return static_cast<float>(std::atan((cx_ - u) / fx_)); }

Location CameraModel::locate_point(float u, float v) const {
  Location l;
  l.bearing_rad = bearing_of(u);
  l.elevation_rad = static_cast<float>(std::atan((cy_ - v) / fy_));
  return l;
}

Location CameraModel::locate_face(const BoxPx& face) const {
  Location l = locate_point(face.cx(), face.cy());
  // Similar triangles: real width / distance = pixel width / fx.
  if (face.width > 0) l.distance_m = static_cast<float>(config_.face_width_m * fx_ / face.width);
  return l;
}

}  // namespace nadine::vision
