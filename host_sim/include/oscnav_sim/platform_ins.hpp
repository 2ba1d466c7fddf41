// Local-level, north-slaved platform INS, simulated as a real mechanisation (docs/design.md §3.3):
//  - the platform is torqued at the rate the INS computer commands from its *indicated*
//    position and velocity (Earth rate + transport rate), plus the gyro drift; its
//    orientation relative to the true NED frame is integrated as a DCM;
//  - accelerometers on the platform sense the true specific force resolved in the
//    (misaligned) platform axes, plus bias and white noise;
//  - velocity and position integrate (Heun) with computed gravity, Coriolis and transport
//    rate from indicated values; the vertical channel is damped by the baro altimeter in a
//    second-order loop: h' = -v_d - k1 (h - h_b), v_d' = ... + k2 (h - h_b).
#pragma once

#include <Eigen/Dense>
#include <array>

#include "oscnav/nav_solution_t.hpp"
#include "oscnav_sim/geodesy.hpp"
#include "oscnav_sim/rng.hpp"
#include "oscnav_sim/scenario.hpp"
#include "oscnav_sim/trajectory.hpp"

namespace oscnav::sim {

struct InsIndication {
  Geodetic pos;                                     // indicated position
  Eigen::Vector3d v_ned = Eigen::Vector3d::Zero();  // [m/s] indicated velocity (computer NED frame)
  Eigen::Vector3d attitude = Eigen::Vector3d::Zero();  // [rad] indicated roll, pitch, yaw
  Eigen::Vector3d f_platform =
      Eigen::Vector3d::Zero();  // [m/s^2] accelerometer output, platform axes
  Eigen::Vector3d omega_cmd =
      Eigen::Vector3d::Zero();  // [rad/s] commanded platform rate (computer frame)
  double baro_alt = 0.0;        // [m] baro reading used by the loop
};

// INS error state in filter order, indicated minus true: the LCM contract's nav_solution_t
// S_* indices (generated from the firmware's ON_STATE_LAYOUT, docs/design.md section 4.1).
using NavState = oscnav::nav_solution_t;
enum InsErrorIndex : int {
  kErrPosN = NavState::S_RN,    // [m] north position error
  kErrPosE = NavState::S_RE,    // [m] east
  kErrAlt = NavState::S_H,      // [m] altitude (up)
  kErrVel = NavState::S_VN,     // [m/s] velocity NED, 3 entries
  kErrPsi = NavState::S_PSIN,   // [rad] platform misalignment psi NED, 3 entries
  kErrBaro = NavState::S_BARO,  // [m] baro altimeter error
  kErrGyro = NavState::S_EPSN,  // [rad/s] gyro drift, 3 entries
  kErrAccel = NavState::S_MUN,  // [m/s^2] accelerometer bias, 3 entries
  kInsErrorStates = NavState::NUM_INS_STATES
};
using InsErrorVector = Eigen::Matrix<double, kInsErrorStates, 1>;

// Specific force in NED implied by a true trajectory sample (Titterton 3.70 rearranged):
// f = a - g + (2 w_ie + w_en) x v.
Eigen::Vector3d true_specific_force_ned(const TrajectorySample& s);

// Earth rate w_ie and transport rate w_en in NED [rad/s] at a position (latitude t, height h)
// and NED velocity v (Titterton 3.72).
struct FrameRates {
  FrameRates(const LatitudeTrig& t, double h, const Eigen::Vector3d& v)
      : w_ie(earth_rate_ned(t)), w_en(transport_rate_ned(t, h, v)) {}
  Eigen::Vector3d w_ie, w_en;
};
// The same with the sample's latitude trigonometry t and frame rates r at hand.
Eigen::Vector3d true_specific_force_ned(const TrajectorySample& s, const LatitudeTrig& t,
                                        const FrameRates& r);

class PlatformIns {
 public:
  PlatformIns(const InsParams& p, const TrajectorySample& truth0, double baro0, double dt, Rng rng);
  // Advances one step from the truth at k to the truth at k+1, with the baro reading at k+1.
  void step(const TrajectorySample& truth_next, double baro_next);

  const InsIndication& indication() const { return ind_; }
  // True errors in filter order; baro_error is the baro reading minus true height [m].
  InsErrorVector errors(const TrajectorySample& truth, double baro_error) const;
  const Eigen::Vector3d& gyro_drift() const { return eps_; }  // [rad/s] platform axes
  const Eigen::Vector3d& accel_bias() const { return mu_; }   // [m/s^2] platform axes
  const Eigen::Matrix3d& c_platform_to_nav() const { return c_pn_; }

 private:
  struct NavState {
    Geodetic pos;
    Eigen::Vector3d v;
  };
  // t: the trigonometry of x.pos.lat (respectively truth.pos.lat), computed once a position.
  NavState derivative(const NavState& x, const LatitudeTrig& t, const Eigen::Vector3d& f,
                      double baro) const;
  Eigen::Vector3d sense(const TrajectorySample& truth, const LatitudeTrig& t, const FrameRates& r);
  void update_attitude_output(const TrajectorySample& truth);

  InsParams p_;
  double dt_;
  Rng rng_;
  NavState nav_;
  Eigen::Matrix3d c_pn_;  // platform -> true NED
  Eigen::Vector3d eps_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d mu_ = Eigen::Vector3d::Zero();
  InsIndication ind_;
  Eigen::Vector3d prev_cmd_ = Eigen::Vector3d::Zero();
  bool has_prev_cmd_ = false;
  double baro_now_ = 0.0;
  TrajectorySample truth_now_;
  Eigen::Vector3d w_in_now_;  // [rad/s] w_ie + w_en of truth_now_ (the last step's w_in_next)
};

}  // namespace oscnav::sim
