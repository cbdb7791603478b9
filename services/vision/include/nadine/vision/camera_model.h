#pragma once
// Pinhole camera from the field of view: bearing, elevation and a rough distance of a face box.
#include "nadine/vision/vision_config.h"
#include "nadine/vision/vision_types.h"

namespace nadine::vision {

class CameraModel {
 public:
  CameraModel(const CameraConfig& config, int width, int height);

  // bearing = atan((cx - u) / fx): positive to the camera's left; elevation = atan((cy - v) / fy).
  Location locate_face(const BoxPx& face) const;
  Location locate_point(float u, float v) const;
  // The bearing seen at pixel column u, in radians.
  float bearing_of(float u) const;

  double fx() const { return fx_; }
  double fy() const { return fy_; }
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  CameraConfig config_;
  int width_, height_;
  double fx_, fy_, cx_, cy_;
};

}  // namespace nadine::vision
