#include "host/vision/stereo_calibration.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace gk::host {
namespace {

using nlohmann::json;

struct ParseError {
  std::string message;
};

double number(const json& obj, const std::string& key, const std::string& path) {
  if (!obj.contains(key)) throw ParseError{path + key + ": missing"};
  const json& v = obj.at(key);
  if (!v.is_number()) throw ParseError{path + key + ": must be a number"};
  return v.get<double>();
}

int integer(const json& obj, const std::string& key, const std::string& path) {
  if (!obj.contains(key)) throw ParseError{path + key + ": missing"};
  const json& v = obj.at(key);
  if (!v.is_number_integer()) throw ParseError{path + key + ": must be an integer"};
  return v.get<int>();
}

const json& object(const json& obj, const std::string& key, const std::string& path) {
  if (!obj.contains(key)) throw ParseError{path + key + ": missing"};
  const json& v = obj.at(key);
  if (!v.is_object()) throw ParseError{path + key + ": must be an object"};
  return v;
}

PinholeIntrinsics intrinsics(const json& j, const std::string& path) {
  PinholeIntrinsics k;
  k.width = integer(j, "width", path);
  k.height = integer(j, "height", path);
  k.fx = number(j, "fx", path);
  k.fy = number(j, "fy", path);
  k.cx = number(j, "cx", path);
  k.cy = number(j, "cy", path);
  if (j.contains("distortion")) {
    const json& d = j.at("distortion");
    if (!d.is_array() || (d.size() != 4 && d.size() != 5)) {
      throw ParseError{path + "distortion: must be an array of 4 or 5 numbers (k1 k2 p1 p2 [k3])"};
    }
    for (std::size_t i = 0; i < d.size(); ++i) {
      if (!d[i].is_number())
        throw ParseError{path + "distortion[" + std::to_string(i) + "]: must be a number"};
      k.distortion[i] = d[i].get<double>();
    }
  }
  return k;
}

RigidTransform transform(const json& j, const std::string& path) {
  RigidTransform t;
  if (!j.contains("rotation")) throw ParseError{path + "rotation: missing"};
  const json& r = j.at("rotation");
  if (!r.is_array() || r.size() != 3) throw ParseError{path + "rotation: must be a 3x3 array of rows"};
  for (std::size_t i = 0; i < 3; ++i) {
    if (!r[i].is_array() || r[i].size() != 3) {
      throw ParseError{path + "rotation[" + std::to_string(i) + "]: must be an array of 3 numbers"};
    }
    for (std::size_t c = 0; c < 3; ++c) {
      if (!r[i][c].is_number()) {
        throw ParseError{path + "rotation[" + std::to_string(i) + "][" + std::to_string(c) +
                         "]: must be a number"};
      }
      t.rotation(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(c)) = r[i][c].get<double>();
    }
  }
  if (!j.contains("translation_m")) throw ParseError{path + "translation_m: missing"};
  const json& p = j.at("translation_m");
  if (!p.is_array() || p.size() != 3) throw ParseError{path + "translation_m: must be an array of 3 numbers"};
  for (std::size_t i = 0; i < 3; ++i) {
    if (!p[i].is_number())
      throw ParseError{path + "translation_m[" + std::to_string(i) + "]: must be a number"};
    t.translation_m(static_cast<Eigen::Index>(i)) = p[i].get<double>();
  }
  return t;
}

std::string check_intrinsics(const PinholeIntrinsics& k, const std::string& p) {
  auto pos = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (k.width <= 0) return p + "width: must be > 0";
  if (k.height <= 0) return p + "height: must be > 0";
  if (!pos(k.fx)) return p + "fx: must be a finite number > 0";
  if (!pos(k.fy)) return p + "fy: must be a finite number > 0";
  if (!std::isfinite(k.cx) || k.cx < 0.0 || k.cx > k.width) return p + "cx: must lie inside [0, width]";
  if (!std::isfinite(k.cy) || k.cy < 0.0 || k.cy > k.height) return p + "cy: must lie inside [0, height]";
  for (std::size_t i = 0; i < k.distortion.size(); ++i) {
    if (!std::isfinite(k.distortion[i])) return p + "distortion[" + std::to_string(i) + "]: must be finite";
  }
  return "";
}

std::string check_transform(const RigidTransform& t, const std::string& p) {
  if (!t.rotation.allFinite()) return p + "rotation: must be finite";
  if (!t.translation_m.allFinite()) return p + "translation_m: must be finite";
  const double ortho =
      (t.rotation * t.rotation.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (ortho > 1e-6) return p + "rotation: must be orthonormal (R R^T = I within 1e-6)";
  if (std::abs(t.rotation.determinant() - 1.0) > 1e-6) return p + "rotation: must have determinant +1";
  return "";
}

}  // namespace

cv::Mat PinholeIntrinsics::distortion_coeffs() const {
  cv::Mat d(1, 5, CV_64F);
  for (int i = 0; i < 5; ++i) d.at<double>(0, i) = distortion[static_cast<std::size_t>(i)];
  return d;
}

bool PinholeIntrinsics::has_distortion() const {
  for (double d : distortion) {
    if (d != 0.0) return true;
  }
  return false;
}

cv::Matx34d StereoCalibration::left_projection() const {
  const cv::Matx33d k = left.camera_matrix();
  return {k(0, 0), k(0, 1), k(0, 2), 0.0, k(1, 0), k(1, 1), k(1, 2), 0.0, k(2, 0), k(2, 1), k(2, 2), 0.0};
}

cv::Matx34d StereoCalibration::right_projection() const {
  cv::Matx34d rt;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) rt(r, c) = right_from_left.rotation(r, c);
    rt(r, 3) = right_from_left.translation_m(r);
  }
  return right.camera_matrix() * rt;
}

std::string validate(const StereoCalibration& c) {
  std::string e = check_intrinsics(c.left, "left.");
  if (e.empty()) e = check_intrinsics(c.right, "right.");
  if (e.empty()) e = check_transform(c.right_from_left, "right_from_left.");
  if (e.empty()) e = check_transform(c.base_from_left, "base_from_left.");
  if (e.empty() && !(c.baseline_m() >= 0.01)) e = "right_from_left.translation_m: baseline must be >= 0.01 m";
  return e;
}

CalibrationLoad parse_stereo_calibration(const std::string& json_text) {
  CalibrationLoad out;
  json j;
  try {
    j = json::parse(json_text);
  } catch (const json::parse_error& e) {
    out.error = std::string("calibration: not valid JSON (") + e.what() + ")";
    return out;
  }
  if (!j.is_object()) {
    out.error = "calibration: must be a JSON object";
    return out;
  }
  try {
    StereoCalibration c;
    c.left = intrinsics(object(j, "left", ""), "left.");
    c.right = intrinsics(object(j, "right", ""), "right.");
    c.right_from_left = transform(object(j, "right_from_left", ""), "right_from_left.");
    if (j.contains("base_from_left"))
      c.base_from_left = transform(object(j, "base_from_left", ""), "base_from_left.");
    out.error = validate(c);
    if (out.error.empty()) out.calibration = c;
  } catch (const ParseError& e) {
    out.error = e.message;
  }
  return out;
}

CalibrationLoad load_stereo_calibration(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    CalibrationLoad out;
    out.error = path + ": cannot open";
    return out;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  CalibrationLoad out = parse_stereo_calibration(ss.str());
  if (!out.error.empty()) out.error = path + ": " + out.error;
  return out;
}

}  // namespace gk::host
