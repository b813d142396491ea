#pragma once
// Rest-to-rest trapezoidal time scaling of a scalar path coordinate s in [0, length], and
// constant-deceleration braking from a moving state. Both are C1 with |s''| <= a, so samples at any rate keep
// their second differences within the limit.
//
// Units: whatever `length` is in (m, rad, or 1 for a normalised path), per second.
// Real-time: @rt_safe, O(1), pure.

namespace gk::fw {

struct ProfileSample {
  double s = 0.0;  // position along the path
  double v = 0.0;  // ds/dt
  double a = 0.0;  // d2s/dt2
};

class TrapezoidProfile {
 public:
  // Plans 0 -> length with |v| <= v_max, |a| <= a_max (all > 0; a zero length gives a zero-duration profile).
  static TrapezoidProfile plan(double length, double v_max, double a_max);

  ProfileSample at(double t_s) const;  // clamped to [0, duration]
  double duration_s() const { return 2.0 * t_acc_ + t_flat_; }
  double peak_speed() const { return v_peak_; }
  double length() const { return length_; }

 private:
  double length_ = 0.0;
  double accel_ = 1.0;
  double v_peak_ = 0.0;
  double t_acc_ = 0.0;
  double t_flat_ = 0.0;
};

// Braking from (s0, v0 >= 0) at constant deceleration a > 0 until rest.
class BrakingProfile {
 public:
  static BrakingProfile plan(double s0, double v0, double a);
  ProfileSample at(double t_s) const;  // clamped to [0, duration]
  double duration_s() const { return duration_; }
  double stop_position() const { return s0_ + 0.5 * v0_ * duration_; }

 private:
  double s0_ = 0.0;
  double v0_ = 0.0;
  double accel_ = 1.0;
  double duration_ = 0.0;
};

}  // namespace gk::fw
