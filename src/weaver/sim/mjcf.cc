#include "weaver/sim/mjcf.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>

#include "weaver/sim/grass.h"
#include "weaver/sim/hfield.h"
#include "weaver/sim/render.h"
#include "weaver/sim/servo.h"

namespace weaver::sim {
namespace {

// Link capsule radius [m]: visual and collision size of the leg links (chosen; the servos
// are about 4 cm wide).
constexpr double kLinkRadius = 0.015;
// The tarsus capsule must end inside the foot sphere so that only the foot touches the ground
// when the tarsus points down.
constexpr double kTarsusRadiusOfFoot = 0.6;
// Links shorter than this are modelled as a sphere carrying the link mass [m].
constexpr double kMinLinkLength = 1e-4;
// Name of the in-memory MJCF file.
constexpr const char* kModelFileName = "weaver_world.xml";
// Sliding friction of the terrain geom. MuJoCo combines two geoms' friction by the maximum,
// so a low value lets the foot (or segment) friction decide.
constexpr double kTerrainFriction = 0.01;

/// printf-style append.
void Add(std::string& xml, const char* format, ...) __attribute__((format(printf, 2, 3)));
void Add(std::string& xml, const char* format, ...) {
  char buf[1024];
  va_list args;
  va_start(args, format);
  const int n = std::vsnprintf(buf, sizeof(buf), format, args);
  va_end(args);
  if (n > 0) xml.append(buf, static_cast<std::size_t>(std::min<int>(n, sizeof(buf) - 1)));
}

/// Axis of each leg joint in its own body frame (model::LegGeometry: Rz, Rx, Ry, Ry, Ry).
const char* JointAxis(JointId joint) {
  switch (joint) {
    case JointId::kCoxa:
      return "0 0 1";
    case JointId::kCoxaT:
      return "1 0 0";
    default:
      return "0 1 0";
  }
}

void AddLeg(std::string& xml, const model::RobotModel& robot, const SimConfig& config, LegId leg) {
  const model::LegGeometry& g = robot.leg_geometry();
  const std::array<double, kJointsPerLeg> lengths = {g.coxa, g.coxa_t, g.femur, g.tibia, g.tarsus};
  const Pose3& X_BL = robot.X_BL(leg);
  const Eigen::Quaterniond q_BL(X_BL.linear());
  const Vec3 p_BL = X_BL.translation();
  const double friction = config.physics.foot_friction;
  const char* collide = "contype=\"2\" conaffinity=\"1\"";
  const double rgba_shade = IsLeftLeg(leg) ? 0.25 : 0.35;

  for (int j = 0; j < kJointsPerLeg; ++j) {
    const auto joint = static_cast<JointId>(j);
    const auto ju = static_cast<std::size_t>(j);
    const std::string name = JointName(leg, joint);
    // Each body sits at the end of the previous link: the chain's translations along x.
    if (j == 0) {
      Add(xml, "<body name=\"%s\" pos=\"%.9g %.9g %.9g\" quat=\"%.9g %.9g %.9g %.9g\">\n",
          name.c_str(), p_BL.x(), p_BL.y(), p_BL.z(), q_BL.w(), q_BL.x(), q_BL.y(), q_BL.z());
    } else {
      Add(xml, "<body name=\"%s\" pos=\"%.9g 0 0\">\n", name.c_str(), lengths[ju - 1]);
    }
    const model::ServoConfig& servo = robot.servo(joint);
    const model::JointLimit& lim = g.limits[ju];
    Add(xml,
        "<joint name=\"%s\" type=\"hinge\" axis=\"%s\" limited=\"true\" range=\"%.9g %.9g\" "
        "armature=\"%.9g\" damping=\"%.9g\" frictionloss=\"%.9g\"/>\n",
        name.c_str(), JointAxis(joint), lim.min, lim.max, servo.armature, servo.viscous_friction,
        servo.coulomb_friction);
    const double mass = robot.links()[ju].mass;
    const double length = lengths[ju];
    const double radius =
        joint == JointId::kTarsus
            ? std::min(kLinkRadius, kTarsusRadiusOfFoot * robot.config().leg.foot_radius)
            : kLinkRadius;
    if (length < kMinLinkLength) {
      Add(xml,
          "<geom name=\"%s_link\" type=\"sphere\" size=\"%.9g\" mass=\"%.9g\" %s "
          "friction=\"%.9g 0.005 0.0001\" rgba=\"%.2f %.2f %.2f 1\"/>\n",
          name.c_str(), radius, mass, collide, friction, rgba_shade, rgba_shade, rgba_shade);
    } else {
      Add(xml,
          "<geom name=\"%s_link\" type=\"capsule\" fromto=\"0 0 0 %.9g 0 0\" size=\"%.9g\" "
          "mass=\"%.9g\" %s friction=\"%.9g 0.005 0.0001\" rgba=\"%.2f %.2f %.2f 1\"/>\n",
          name.c_str(), length, radius, mass, collide, friction, rgba_shade, rgba_shade,
          rgba_shade);
    }
  }
  // The foot sphere is centred on the tip F; it carries no mass (the tarsus link has it).
  Add(xml,
      "<geom name=\"%s\" type=\"sphere\" pos=\"%.9g 0 0\" size=\"%.9g\" density=\"0\" %s "
      "condim=\"3\" friction=\"%.9g 0.005 0.0001\" rgba=\"0.1 0.1 0.1 1\"/>\n",
      FootGeomName(leg).c_str(), g.tarsus, robot.config().leg.foot_radius, collide, friction);
  for (int j = 0; j < kJointsPerLeg; ++j) xml += "</body>\n";
}

void AddCameras(std::string& xml, const CameraConfig& camera) {
  // MuJoCo cameras look along -z with y up. Pitched down by theta about y_B, the view
  // direction is (cos, 0, -sin) and the image up axis (sin, 0, cos); image x is -y_B.
  const double s = std::sin(camera.mount_pitch);
  const double c = std::cos(camera.mount_pitch);
  const auto& m = camera.mount_position;
  const double fovy_deg = camera.fovy * 180.0 / kPi;
  for (int side = 0; side < 2; ++side) {
    const double y = (side == 0 ? 0.5 : -0.5) * camera.baseline;
    Add(xml,
        "<camera name=\"%s\" pos=\"%.9g %.9g %.9g\" xyaxes=\"0 -1 0 %.9g 0 %.9g\" "
        "fovy=\"%.9g\"/>\n",
        side == 0 ? kLeftCameraName : kRightCameraName, m[0], m[1] + y, m[2], s, c, fovy_deg);
  }
}

}  // namespace

std::string JointName(LegId leg, JointId joint) {
  return std::string(kLegNames[Idx(leg)]) + "_" + kJointNames[static_cast<std::size_t>(joint)];
}

std::string FootGeomName(LegId leg) { return std::string(kLegNames[Idx(leg)]) + "_foot"; }

std::string BuildWorldMjcf(const model::RobotModel& robot, const SimConfig& config,
                           const Terrain& terrain, const CameraConfig& camera,
                           bool with_decoration) {
  const Heightfield& hf = terrain.hfield;
  if (hf.rows < 2 || hf.cols < 2 ||
      hf.heights.size() != static_cast<std::size_t>(hf.rows) * static_cast<std::size_t>(hf.cols)) {
    throw std::invalid_argument("BuildWorldMjcf: terrain heightfield is " +
                                std::to_string(hf.rows) + " x " + std::to_string(hf.cols) +
                                " with " + std::to_string(hf.heights.size()) + " samples");
  }
  const model::RobotConfig& rc = robot.config();
  const PhysicsConfig& phys = config.physics;
  std::string xml;
  xml.reserve(32 * 1024);

  Add(xml, "<mujoco model=\"weaver\">\n<compiler angle=\"radian\" inertiafromgeom=\"true\"/>\n");
  Add(xml,
      "<option timestep=\"%.9g\" gravity=\"0 0 %.9g\" integrator=\"Euler\" solver=\"Newton\" "
      "cone=\"%s\" iterations=\"%d\" tolerance=\"%.9g\" noslip_iterations=\"%d\"/>\n",
      phys.timestep, -kGravity, kFrictionConeNames[static_cast<std::size_t>(phys.friction_cone)],
      phys.solver_iterations, phys.solver_tolerance, phys.noslip_iterations);
  Add(xml, "<size nconmax=\"%d\" njmax=\"%d\"/>\n", phys.max_contacts, phys.max_constraint_rows);
  Add(xml, "<visual><global offwidth=\"%d\" offheight=\"%d\"/></visual>\n", camera.width,
      camera.height);
  // The cameras' visual model draws the terrain in tiles (hfield.h); the physics has one hfield.
  xml += "<asset>\n" +
         (with_decoration ? TerrainTilesAssetMjcf(terrain) : HeightfieldAssetMjcf(terrain)) +
         "</asset>\n";

  xml += "<worldbody>\n";
  Add(xml, "<light directional=\"true\" pos=\"0 0 5\" dir=\"0.3 0.2 -1\" castshadow=\"false\"/>\n");
  char terrain_attributes[160];
  std::snprintf(terrain_attributes, sizeof(terrain_attributes),
                "contype=\"1\" conaffinity=\"2\" condim=\"3\" friction=\"%.9g 0.005 0.0001\"",
                kTerrainFriction);
  if (with_decoration) {
    xml += TerrainTilesGeomMjcf(terrain) + GrassMjcf(terrain);
  } else {
    xml += HeightfieldGeomMjcf(terrain, terrain_attributes);
  }
  // Loose stones: free ellipsoids that collide with the ground, the robot and each other.
  for (std::size_t k = 0; k < terrain.stones.size(); ++k) {
    const Stone& st = terrain.stones[k];
    Add(xml,
        "<body name=\"stone_%zu\" pos=\"%.9g %.9g %.9g\" quat=\"%.9g 0 0 %.9g\">"
        "<freejoint/><geom type=\"ellipsoid\" size=\"%.9g %.9g %.9g\" mass=\"%.9g\" "
        "contype=\"3\" conaffinity=\"3\" condim=\"3\" friction=\"%.9g 0.005 0.0001\" "
        "rgba=\"0.55 0.52 0.48 1\"/></body>\n",
        k, st.p_W.x(), st.p_W.y(), st.p_W.z(), std::cos(0.5 * st.yaw), std::sin(0.5 * st.yaw),
        st.half_size.x(), st.half_size.y(), st.half_size.z(), st.mass, st.friction);
  }

  // The torso starts at the nominal stance height over the start point; World refines it.
  const double x0 = phys.start_xy[0];
  const double y0 = phys.start_xy[1];
  const double z0 = hf.HeightAt(x0, y0) + rc.stance.height + rc.leg.foot_radius;
  const Eigen::Quaterniond q_WB(Eigen::AngleAxisd(phys.start_yaw, Vec3::UnitZ()));
  Add(xml, "<body name=\"%s\" pos=\"%.9g %.9g %.9g\" quat=\"%.9g %.9g %.9g %.9g\">\n",
      kTorsoBodyName, x0, y0, z0, q_WB.w(), q_WB.x(), q_WB.y(), q_WB.z());
  Add(xml, "<freejoint name=\"%s\"/>\n", kRootJointName);
  Add(xml,
      "<geom name=\"torso_box\" type=\"box\" size=\"%.9g %.9g %.9g\" mass=\"%.9g\" "
      "contype=\"2\" conaffinity=\"1\" friction=\"%.9g 0.005 0.0001\" "
      "rgba=\"0.6 0.6 0.65 1\"/>\n",
      0.5 * rc.body_size[0], 0.5 * rc.body_size[1], 0.5 * rc.body_size[2],
      rc.body_mass + rc.battery_mass, phys.foot_friction);
  const auto& mp = camera.mount_position;
  Add(xml, "<site name=\"%s\" pos=\"%.9g %.9g %.9g\" size=\"0.01\"/>\n", kImuSiteName, mp[0], mp[1],
      mp[2]);
  AddCameras(xml, camera);
  for (LegId leg : kAllLegs) AddLeg(xml, robot, config, leg);
  xml += "</body>\n</worldbody>\n";

  // Torque motors in JointIndex order; the servo model computes their torque every step and
  // bounds it by its own electrical envelope (a braking servo may exceed its stall torque).
  xml += "<actuator>\n";
  for (LegId leg : kAllLegs) {
    for (int j = 0; j < kJointsPerLeg; ++j) {
      const std::string name = JointName(leg, static_cast<JointId>(j));
      Add(xml, "<motor name=\"%s\" joint=\"%s\" gear=\"1\" ctrllimited=\"false\"/>\n", name.c_str(),
          name.c_str());
    }
  }
  xml += "</actuator>\n<sensor>\n";
  Add(xml, "<gyro name=\"%s\" site=\"%s\"/>\n", kImuGyroName, kImuSiteName);
  Add(xml, "<accelerometer name=\"%s\" site=\"%s\"/>\n", kImuAccelName, kImuSiteName);
  Add(xml, "<framequat name=\"%s\" objtype=\"site\" objname=\"%s\"/>\n", kImuQuatName,
      kImuSiteName);
  xml += "</sensor>\n</mujoco>\n";
  return xml;
}

mjModel* LoadMjcfString(const std::string& xml, std::string* error) {
  // mjVFS holds 2000 file slots (~2 MB): keep it off the stack.
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), kModelFileName, static_cast<int>(xml.size())) != 0) {
    if (error != nullptr) *error = "cannot create the in-memory model file";
    return nullptr;
  }
  const int index = mj_findFileVFS(vfs.get(), kModelFileName);
  std::memcpy(vfs->filedata[index], xml.data(), xml.size());
  char message[1024] = "";
  mjModel* m = mj_loadXML(kModelFileName, vfs.get(), message, sizeof(message));
  mj_deleteVFS(vfs.get());
  if (m == nullptr && error != nullptr) *error = message;
  return m;
}

}  // namespace weaver::sim
