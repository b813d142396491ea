#pragma once
// Ground-truth probes: figures of a lockstep run read from the plant (the firmware and the host never see
// them), for reports and verdicts. Every session samples its probes once per tick, after the plant stepped:
//   LiftProbe   the object's highest rise above its start height (over the samples taken while the window
//               is open) and its rise at the latest sample;
//   HoldProbe   how long the object has been at least a rise above its start height and moving with the TCP
//               (its position in the TCP frame within a drift of where it was when the hold began);
//   SlipProbe   the object's displacement in the TCP frame from a start mark to the latest sample.
// Units: m, s, deg as the figure names say. Not real-time code (reads poses from Simbody); not thread-safe.
// Ownership: a probe keeps an object index, never the plant: every call passes the plant it reads.

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "hal/base/time.hpp"
#include "sim/plant/plant.hpp"

namespace gk::sim {

// One figure of a probe: a report key with its unit suffix, empty until the probe has a value.
struct GroundTruthFigure {
  std::string name;
  std::optional<double> value;
};

class GroundTruthProbe {
 public:
  virtual ~GroundTruthProbe() = default;
  // Reads the plant after a tick at virtual time `now_ns` (non-decreasing). Call once per tick.
  virtual void sample(const Plant& plant, TimeNs now_ns) = 0;
  // The figures so far, in a fixed order.
  virtual std::vector<GroundTruthFigure> figures() const = 0;
};

// The object's height above where it started (world z, m); restart() moves the start to its height now.
class ObjectRise {
 public:
  ObjectRise(const Plant& plant, int object);
  void restart(const Plant& plant);
  double rise_m(const Plant& plant) const;
  int object() const { return object_; }

 private:
  int object_;
  double start_z_m_;
};

class LiftProbe final : public GroundTruthProbe {
 public:
  // `object`: a plant object index (find_object()); the start height is its height now.
  LiftProbe(const Plant& plant, int object) : rise_(plant, object) {}

  // Samples taken while the window is closed update only the final rise (open by default).
  void set_window(bool open) { window_open_ = open; }
  // The start height becomes the object's height now (the figures so far stand).
  void restart(const Plant& plant) { rise_.restart(plant); }

  void sample(const Plant& plant, TimeNs now_ns) override;
  std::vector<GroundTruthFigure> figures() const override;  // lift_m, final_rise_m

  double lift_m() const { return lift_m_; }              // highest rise in the window, at least 0
  double final_rise_m() const { return final_rise_m_; }  // rise at the latest sample (0 before one)

 private:
  ObjectRise rise_;
  bool window_open_ = true;
  double lift_m_ = 0.0;
  double final_rise_m_ = 0.0;
};

struct HoldCriteria {
  double min_rise_m = 0.02;   // lifted: at least this far above the start height
  double max_drift_m = 0.01;  // with the TCP: the object's position in the TCP frame moved at most this
  double required_s = 2.0;    // held() once a hold lasted this long
};

class HoldProbe final : public GroundTruthProbe {
 public:
  HoldProbe(const Plant& plant, int object, const HoldCriteria& criteria)
      : rise_(plant, object), criteria_(criteria) {}

  // The start height becomes the object's height now (a hold in progress goes on).
  void restart(const Plant& plant) { rise_.restart(plant); }

  // A hold begins at the first sample that is lifted; it lasts while every sample is lifted and with the
  // TCP, and ends at the first one that is not (the next lifted sample begins a new one).
  void sample(const Plant& plant, TimeNs now_ns) override;
  std::vector<GroundTruthFigure> figures() const override;  // held_s, holding

  double held_s() const { return held_s_; }                      // longest hold so far
  bool holding() const { return since_ns_.has_value(); }         // a hold lasts at the latest sample
  bool held() const { return held_s_ >= criteria_.required_s; }  // a hold lasted required_s

 private:
  ObjectRise rise_;
  HoldCriteria criteria_;
  std::optional<TimeNs> since_ns_;
  Eigen::Vector3d start_in_tcp_ = Eigen::Vector3d::Zero();
  double held_s_ = 0.0;
};

class SlipProbe final : public GroundTruthProbe {
 public:
  explicit SlipProbe(int object) : object_(object) {}

  // The start mark: the object's pose in the TCP frame now. Only the first call marks.
  void mark(const Plant& plant);
  bool marked() const { return start_.has_value(); }

  // After the mark, the latest sample is the end mark.
  void sample(const Plant& plant, TimeNs now_ns) override;
  std::vector<GroundTruthFigure> figures() const override;  // slip_m, slip_deg

  // Start mark -> end mark: distance (m) and rotation angle (deg); empty before both marks.
  std::optional<double> slip_m() const;
  std::optional<double> slip_deg() const;

 private:
  int object_;
  std::optional<Eigen::Isometry3d> start_, end_;
};

}  // namespace gk::sim
