#pragma once
/// Impedance controller of one leg (paper sec 4.2.2, equations (10) and (11), Appendix A).

#include "weaver/common/config.h"
#include "weaver/common/types.h"

namespace weaver::control {

/// Parameters of the impedance controller (YAML section "impedance").
///
/// Appendix A writes "omega0 = c_virt / m_virt = 0.89 s^-1", which is dimensionally
/// inconsistent. omega0 is the natural frequency sqrt(c_virt / m_virt) [rad/s]; of the
/// readings the printed number allows (0.89 rad/s, omega0^2 = 0.89 s^-2, 0.89 Hz) the one kept
/// is the one under which low virtual stiffness moves the body more on flat ground than high
/// stiffness, the paper's qualitative claim (criterion fixed in advance, docs/paper_to_code.md;
/// `scripts/measure-mechanisms`): only 0.89 Hz passes, omega0 = 2 pi 0.89 = 5.592 rad/s.
/// With the damping ratio D = b_virt / (2 sqrt(m_virt c_virt)) the virtual mass and
/// damper follow from the stiffness: m_virt = c_virt / omega0^2, b_virt = 2 D c_virt / omega0.
/// omega0 and D are held while the adaptation changes c_virt (20), so the foot's dynamics keep
/// their speed and damping and only the static compliance -F_z / c_virt changes.
struct ImpedanceConfig {
  double omega0 = 5.592;         ///< natural frequency sqrt(c_virt / m_virt) [rad/s]
  double damping_ratio = 0.7;    ///< D of Appendix A [-]
  double c_virt = 1.06e3;        ///< initial (non-adaptive, Table 2) virtual stiffness [N/m]
  double max_deflection = 0.06;  ///< bound on |delta z_r| [m]

  /// The single field list: loading, printing and validation (common/config.h).
  template <class V>
  void VisitFields(V& v) {
    v.Field("omega0", omega0,
            {"rad/s",
             {0.01, 100.0},
             "natural frequency sqrt(c_virt/m_virt) of (10): Appendix A's 0.89 read as Hz "
             "(criterion in docs/paper_to_code.md)"});
    v.Field("damping_ratio", damping_ratio,
            {"-", {0.01, 10.0}, "damping ratio D = b_virt/(2 sqrt(m_virt c_virt)) of (10)"});
    v.Field("c_virt", c_virt,
            {"N/m", {1.0, 1.0e6}, "initial virtual stiffness (Table 2 non-adaptive value)"});
    v.Field("max_deflection", max_deflection,
            {"m", {0.001, 0.3}, "bound on |delta z_r| of (10)-(11)"});
  }
};

/// Result of ImpedanceController::Update.
enum class ImpedanceStatus {
  kOk,
  kClamped,        ///< |delta z_r| hit max_deflection; its velocity was zeroed
  kInputRejected,  ///< non-finite force or dt <= 0: the state was held
};

/// Solves (10), -F_z = m_virt dd(dz) + b_virt d(dz) + c_virt dz, with classic fourth-order
/// Runge-Kutta at the control rate (F_z held constant over the tick), and applies (11),
/// p_d = (x_r, y_r, z_r - dz), in the leg frame L. F_z is the z_L component of the ground
/// reaction force on the foot [N], positive pushing the foot up; a positive F_z thus gives a
/// negative dz and raises the foot (the leg yields). No heap, no throw.
class ImpedanceController {
 public:
  /// Builds the component from its configuration (setup; may allocate).
  explicit ImpedanceController(const ImpedanceConfig& config);

  /// Sets the virtual stiffness c_virt [N/m] (> 0, finite; otherwise ignored and false is
  /// returned). The state (dz, d(dz)/dt) is kept, so the output stays continuous.
  bool SetStiffness(double c_virt);

  /// Advances (10) by `dt` [s] under foot force `F_z` [N].
  ImpedanceStatus Update(double F_z, double dt);

  /// Zero deflection and velocity.
  void Reset();

  /// Equation (11): the desired foot position p_d from the reference p_r (both in L) [m].
  Vec3 Apply(const Vec3& p_r) const { return Vec3(p_r.x(), p_r.y(), p_r.z() - dz_); }

  double dz() const { return dz_; }          ///< delta z_r [m]
  double dz_dot() const { return dz_dot_; }  ///< d(delta z_r)/dt [m/s]
  double c_virt() const { return c_virt_; }  ///< [N/m]
  double m_virt() const;                     ///< c_virt / omega0^2 [kg]
  double b_virt() const;                     ///< 2 D c_virt / omega0 [N s/m]
  /// The configuration it was built with.
  const ImpedanceConfig& config() const { return config_; }

 private:
  ImpedanceConfig config_;
  double c_virt_ = 0.0;
  double dz_ = 0.0;
  double dz_dot_ = 0.0;
};

}  // namespace weaver::control
