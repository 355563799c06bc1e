// Prescribed vessel motion as pure kinematics of time (LAMMPS fix wall/gran wiggle):
// z_v(t) = A(t) sin(omega (t - t0)), with A ramping linearly up from 0 over
// ramp_up and, optionally, down to 0 over the ramp_down before t_end.
// Outside [t0, t_end] the vessel is at rest at z = 0.
#pragma once

#include <cmath>
#include <limits>

namespace vibrobed {

struct VesselMotion {
  double amplitude = 0.0;  // a = Gamma g / omega^2
  double omega = 1.0;
  double t0 = 0.0;         // start of the motion
  double ramp_up = 0.0;    // duration of the linear amplitude ramp
  double ramp_down = 0.0;  // duration of the ramp to rest before t_end (0: none)
  double t_end = std::numeric_limits<double>::infinity();

  static VesselMotion AtRest() { return {}; }

  // Amplitude envelope and its time derivative.
  void Envelope(double t, double& a, double& da) const {
    const double s = t - t0;
    if (s <= 0.0 || t >= t_end || amplitude == 0.0) {
      a = 0.0;
      da = 0.0;
      return;
    }
    a = amplitude;
    da = 0.0;
    if (ramp_up > 0.0 && s < ramp_up) {
      a = amplitude * s / ramp_up;
      da = amplitude / ramp_up;
    }
    const double left = t_end - t;
    if (ramp_down > 0.0 && left < ramp_down) {
      const double scale = left / ramp_down;
      da = da * scale - a / ramp_down;
      a *= scale;
    }
  }

  double Position(double t) const {
    double a, da;
    Envelope(t, a, da);
    return a * std::sin(omega * (t - t0));
  }

  // Includes the ramp term dA/dt sin(omega t), so position and velocity stay consistent.
  double Velocity(double t) const {
    double a, da;
    Envelope(t, a, da);
    const double phase = omega * (t - t0);
    return da * std::sin(phase) + a * omega * std::cos(phase);
  }
};

}  // namespace vibrobed
