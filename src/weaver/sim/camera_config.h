#pragma once
/// Stereo camera mount and image parameters (sec 3.1: two cameras on a mount whose pitch is
/// set by a lockable revolute joint). YAML section "camera".

#include <array>

#include "weaver/common/config.h"

namespace weaver::sim {

struct CameraConfig {
  double rate = 5.0;          ///< frames per second [Hz]
  int width = 320;            ///< image width [px]
  int height = 240;           ///< image height [px]
  double fovy = 1.0472;       ///< vertical field of view [rad] (60 deg)
  double baseline = 0.1;      ///< distance between the optical centres [m]
  double mount_pitch = 0.70;  ///< downward pitch of the mount [rad] (sees ~0.3-1.0 m ahead)
  std::array<double, 3> mount_position = {0.19, 0.0, 0.06};  ///< mount in B [m]
  double near = 0.05;                                        ///< near clip plane [m]
  double far = 5.0;                                          ///< far clip plane [m]

  template <class V>
  void VisitFields(V& v) {
    v.Field("rate", rate, {"Hz", {0.1, 60.0}, "stereo frame rate"});
    v.Field("width", width, {"px", {32, 1920}, "image width"});
    v.Field("height", height, {"px", {24, 1440}, "image height"});
    v.Field("fovy", fovy, {"rad", {0.2, 2.5}, "vertical field of view"});
    v.Field("baseline", baseline, {"m", {0.01, 0.5}, "stereo baseline"});
    v.Field("mount_pitch", mount_pitch,
            {"rad", {-0.2, 1.57}, "downward pitch of the camera mount"});
    v.Field("mount_position", mount_position, {"m", {-1.0, 1.0}, "camera mount centre in B"});
    v.Field("near", near, {"m", {0.001, 1.0}, "near clip plane"});
    v.Field("far", far, {"m", {1.0, 100.0}, "far clip plane"});
  }
};

}  // namespace weaver::sim
