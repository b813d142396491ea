#include "sim/devices/stereo_camera.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "sim/plant/surface_mesh.hpp"
#include "sim/plant/ur5_data.hpp"

namespace gk::sim {
namespace {

using Triangle = CameraScene::Triangle;

void add_mesh(const SurfaceMesh& mesh, const Eigen::Isometry3d& pose, const cv::Scalar& colour,
              double ambient, bool underlay, std::vector<Triangle>* out) {
  for (const auto& f : mesh.faces) {
    Triangle t;
    for (int k = 0; k < 3; ++k)
      t.world[static_cast<std::size_t>(k)] =
          pose * mesh.vertices[static_cast<std::size_t>(f[static_cast<std::size_t>(k)])];
    t.colour = colour;
    t.ambient = ambient;
    t.underlay = underlay;
    out->push_back(t);
  }
}

void add_sphere(const Eigen::Vector3d& centre, double radius, const cv::Scalar& colour, double ambient,
                std::vector<CameraScene::Sphere>* out) {
  CameraScene::Sphere b;
  b.centre_world = centre;
  b.radius_m = radius;
  b.colour = colour;
  b.ambient = ambient;
  out->push_back(b);
}

// Coarse links: a cylinder from each DH frame origin to the next (skipped when shorter than 1 cm), radii
// about the UR5's housings, thinner towards the wrist.
void add_arm(const Plant& plant, const StereoCameraConfig& c, std::vector<Triangle>* out) {
  const std::array<Eigen::Isometry3d, 7> f = arm_dh_frames(plant);
  for (std::size_t i = 1; i < f.size(); ++i) {
    const Eigen::Vector3d a = f[i - 1].translation(), b = f[i].translation();
    const double len = (b - a).norm();
    const double radius = c.arm_link_radius_m[i - 1];
    if (len < 0.01 || radius <= 0.0) continue;
    const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), (b - a) / len);
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = q.toRotationMatrix();
    pose.translation() = 0.5 * (a + b);
    add_mesh(make_cylinder_mesh(radius, len, 0.05), pose, c.arm_colour, c.ambient, false, out);
  }
}

CameraScene scene(const Plant& plant, const StereoCameraConfig& c) {
  CameraScene sc;
  std::vector<Triangle>& tris = sc.triangles;
  const TableConfig& table = plant.config().table;
  const SurfaceMesh slab = make_box_mesh(Eigen::Vector3d(table.size.x(), table.size.y(), 1e-3), 0.1);
  add_mesh(slab,
           Eigen::Isometry3d(Eigen::Translation3d(table.center.x(), table.center.y(), table.top_z - 0.5e-3)),
           c.table_colour, c.ambient, true, &tris);
  for (int i = 0; i < plant.object_count(); ++i) {
    add_mesh(plant.object_surface(i), plant.object_pose(i), c.object_colour, c.ambient, false, &tris);
  }
  if (c.draw_arm) add_arm(plant, c, &tris);
  for (const ObjectMarker& m : c.object_markers) {
    if (m.object < 0 || m.object >= plant.object_count()) continue;
    add_sphere(plant.object_pose(m.object) * m.offset_in_object, m.radius_m, m.colour, c.marker_ambient,
               &sc.spheres);
  }
  if (!c.draw_markers) return sc;
  add_sphere(plant.wrist_marker_center(), plant.config().marker.radius_m, c.marker_colour, c.marker_ambient,
             &sc.spheres);
  const Eigen::Isometry3d flange = plant.end_effector_pose();
  for (const FlangeMarker& m : c.flange_markers) {
    add_sphere(flange * m.offset_in_flange, m.radius_m, m.colour, c.marker_ambient, &sc.spheres);
  }
  return sc;
}

// Depth-buffered rasteriser over a supersampled grid. Sample (X, Y) sits at pixel coordinate
// ((X + 0.5) / s - 0.5, (Y + 0.5) / s - 0.5); a pixel is the mean of its s x s samples.
class Raster {
 public:
  Raster(const CameraIntrinsics& k, int s, const cv::Scalar& background)
      : k_(k),
        s_(s),
        w_(k.width * s),
        h_(k.height * s),
        colour_(h_, w_, CV_32FC3, cv::Scalar(background[0], background[1], background[2])),
        depth_(h_, w_, CV_32F, cv::Scalar(std::numeric_limits<float>::infinity())) {}

  // Sample-grid coordinates of a camera-frame point (z > 0).
  Eigen::Vector2d project(const Eigen::Vector3d& p) const {
    const double u = k_.fx * p.x() / p.z() + k_.cx, v = k_.fy * p.y() / p.z() + k_.cy;
    return {s_ * (u + 0.5) - 0.5, s_ * (v + 0.5) - 0.5};
  }

  void triangle(const std::array<Eigen::Vector3d, 3>& p, const cv::Vec3f& colour, float depth_bias) {
    std::array<Eigen::Vector2d, 3> q;
    for (std::size_t i = 0; i < 3; ++i) q[i] = project(p[i]);
    const double area = (q[1] - q[0]).x() * (q[2] - q[0]).y() - (q[1] - q[0]).y() * (q[2] - q[0]).x();
    if (std::abs(area) < 1e-12) return;
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({q[0].x(), q[1].x(), q[2].x()}))));
    const int x1 = std::min(w_ - 1, static_cast<int>(std::ceil(std::max({q[0].x(), q[1].x(), q[2].x()}))));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({q[0].y(), q[1].y(), q[2].y()}))));
    const int y1 = std::min(h_ - 1, static_cast<int>(std::ceil(std::max({q[0].y(), q[1].y(), q[2].y()}))));
    if (x0 > x1 || y0 > y1) return;
    const double inv_area = 1.0 / area;
    const std::array<double, 3> iz = {1.0 / p[0].z(), 1.0 / p[1].z(), 1.0 / p[2].z()};
    auto edge = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b, double x, double y) {
      return (b.x() - a.x()) * (y - a.y()) - (b.y() - a.y()) * (x - a.x());
    };
    for (int y = y0; y <= y1; ++y) {
      float* drow = depth_.ptr<float>(y);
      cv::Vec3f* crow = colour_.ptr<cv::Vec3f>(y);
      for (int x = x0; x <= x1; ++x) {
        const double l0 = edge(q[1], q[2], x, y) * inv_area;
        const double l1 = edge(q[2], q[0], x, y) * inv_area;
        const double l2 = 1.0 - l0 - l1;
        if (l0 < 0.0 || l1 < 0.0 || l2 < 0.0) continue;
        const float z = static_cast<float>(1.0 / (l0 * iz[0] + l1 * iz[1] + l2 * iz[2])) + depth_bias;
        if (z >= drow[x]) continue;
        drow[x] = z;
        crow[x] = colour;
      }
    }
  }

  // A ball: per sample, the first intersection of the viewing ray with the sphere; Lambert shading with
  // the true normal. light: unit vector towards the light, camera frame.
  void sphere(const Eigen::Vector3d& c, double r, const cv::Scalar& colour, double ambient,
              const Eigen::Vector3d& light) {
    const Eigen::Vector2d q = project(c);
    const double reach = s_ * (k_.fx * r / (c.z() - r) * 1.5 + 2.0);
    const int x0 = std::max(0, static_cast<int>(std::floor(q.x() - reach)));
    const int x1 = std::min(w_ - 1, static_cast<int>(std::ceil(q.x() + reach)));
    const int y0 = std::max(0, static_cast<int>(std::floor(q.y() - reach)));
    const int y1 = std::min(h_ - 1, static_cast<int>(std::ceil(q.y() + reach)));
    const double cc = c.squaredNorm() - r * r;
    for (int y = y0; y <= y1; ++y) {
      float* drow = depth_.ptr<float>(y);
      cv::Vec3f* crow = colour_.ptr<cv::Vec3f>(y);
      const double dy = ((y + 0.5) / s_ - 0.5 - k_.cy) / k_.fy;
      for (int x = x0; x <= x1; ++x) {
        const Eigen::Vector3d d(((x + 0.5) / s_ - 0.5 - k_.cx) / k_.fx, dy, 1.0);
        const double a = d.squaredNorm(), b = d.dot(c);  // |t d - c|^2 = r^2: a t^2 - 2 b t + cc = 0
        const double disc = b * b - a * cc;
        if (disc < 0.0) continue;
        const double t = (b - std::sqrt(disc)) / a;  // z of the hit (d.z = 1)
        const float z = static_cast<float>(t);
        if (z >= drow[x]) continue;
        const Eigen::Vector3d n = (t * d - c) / r;
        const double shade = ambient + (1.0 - ambient) * std::abs(n.dot(light));
        drow[x] = z;
        crow[x] = cv::Vec3f(static_cast<float>(colour[0] * shade), static_cast<float>(colour[1] * shade),
                            static_cast<float>(colour[2] * shade));
      }
    }
  }

  // The image (CV_32FC3, 0..255 scale): each pixel the mean of its samples.
  cv::Mat image() const {
    if (s_ == 1) return colour_;
    cv::Mat out;
    cv::resize(colour_, out, cv::Size(k_.width, k_.height), 0, 0, cv::INTER_AREA);
    return out;
  }

 private:
  CameraIntrinsics k_;
  int s_, w_, h_;
  cv::Mat colour_, depth_;
};

cv::Mat render_view(const CameraScene& sc, const CameraIntrinsics& k,
                    const Eigen::Isometry3d& camera_from_world,
                    const Eigen::Matrix3d& world_rotation_to_camera, const StereoCameraConfig& c) {
  Raster raster(k, std::clamp(c.supersample, 1, 4), c.background);
  const Eigen::Vector3d light = c.light_direction.normalized();
  for (const Triangle& t : sc.triangles) {
    std::array<Eigen::Vector3d, 3> p;
    bool visible = true;
    for (std::size_t i = 0; i < 3; ++i) {
      p[i] = camera_from_world * t.world[i];
      if (p[i].z() < c.near_m) visible = false;
    }
    if (!visible) continue;
    Eigen::Vector3d n = (t.world[1] - t.world[0]).cross(t.world[2] - t.world[0]);
    if (n.norm() < 1e-15) continue;
    n.normalize();
    const double shade = t.ambient + (1.0 - t.ambient) * std::abs(n.dot(light));
    const cv::Scalar col = t.colour * shade;
    raster.triangle(
        p, cv::Vec3f(static_cast<float>(col[0]), static_cast<float>(col[1]), static_cast<float>(col[2])),
        t.underlay ? 1e-3f : 0.0f);
  }
  const Eigen::Vector3d light_camera = world_rotation_to_camera * light;
  for (const CameraScene::Sphere& b : sc.spheres) {
    const Eigen::Vector3d centre = camera_from_world * b.centre_world;
    if (centre.z() - b.radius_m < c.near_m) continue;
    raster.sphere(centre, b.radius_m, b.colour, b.ambient, light_camera);
  }
  return raster.image();
}

cv::Mat sensor(const cv::Mat& ideal, double gain, const StereoCameraConfig& c, NoiseSource& noise) {
  cv::Mat f = ideal * gain;
  if (c.blur_sigma_px > 0.0) cv::GaussianBlur(f, f, cv::Size(0, 0), c.blur_sigma_px);
  if (c.noise_sigma > 0.0) {
    cv::Mat n(f.size(), CV_32FC3);
    cv::RNG rng(noise.next());
    rng.fill(n, cv::RNG::NORMAL, 0.0, c.noise_sigma);
    f += n;
  }
  cv::Mat out;
  f.convertTo(out, CV_8UC3);  // rounds and saturates to 0..255
  return out;
}

}  // namespace

std::vector<FlangeMarker> default_flange_markers() {
  return {
      {Eigen::Vector3d(0.07, 0.0, -0.025), 0.015, cv::Scalar(40, 190, 40)},        // green
      {Eigen::Vector3d(0.106, 0.028, 0.02), 0.015, cv::Scalar(220, 50, 40)},       // blue
      {Eigen::Vector3d(-0.023, -0.087, -0.025), 0.015, cv::Scalar(40, 210, 220)},  // yellow
  };
}

std::vector<cv::Scalar> object_marker_colours() {
  return {cv::Scalar(20, 134, 240), cv::Scalar(220, 40, 220),
          cv::Scalar(230, 30, 130)};  // orange, magenta, violet
}

std::array<Eigen::Isometry3d, 7> arm_dh_frames(const Plant& plant) {
  const ArmConfig& a = plant.config().arm;
  std::array<Eigen::Isometry3d, 7> f;
  f[0] = a.base_pose;
  for (int i = 0; i < ur5::kJoints; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const double s = a.calibration.link_length_scale[k];
    const ur5::DhRow& dh = ur5::kDh[k];
    const double q = plant.joint_position(i) + a.calibration.joint_offset_rad[k];
    f[k + 1] = f[k] * Eigen::AngleAxisd(q, Eigen::Vector3d::UnitZ()) *
               Eigen::Translation3d(dh.a * s, 0.0, dh.d * s) *
               Eigen::AngleAxisd(dh.alpha, Eigen::Vector3d::UnitX());
  }
  return f;
}

Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                          const Eigen::Vector3d& up) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d x = z.cross(up);
  if (x.norm() < 1e-9) x = z.unitOrthogonal();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);  // image down
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear().col(0) = x;
  t.linear().col(1) = y;
  t.linear().col(2) = z;
  t.translation() = eye;
  return t;
}

StereoCamera::StereoCamera(const StereoCameraConfig& config)
    : config_(config), noise_(derive_seed(config.seed, "stereo_camera")) {}

bool StereoCamera::update(const Plant& plant, double t, StereoFrame* frame) {
  if (!due(t)) return false;
  *frame = render(plant, t);
  const double period = 1.0 / config_.rate_hz;
  while (next_capture_s_ <= t + 1e-9) next_capture_s_ += period;
  return true;
}

CameraScene StereoCamera::snapshot(const Plant& plant) const {
  return scene(plant, config_);
}

StereoFrame StereoCamera::render(const Plant& plant, double t) {
  return render(snapshot(plant), t);
}

StereoFrame StereoCamera::render(const CameraScene& snap, double t) {
  StereoFrame f;
  f.index = frames_++;
  f.capture_time_s = t;
  f.exposure_gain = std::max(0.2, 1.0 + noise_.gaussian(config_.exposure_sigma));
  const Eigen::Isometry3d left_from_world = config_.world_from_left.inverse();
  const Eigen::Isometry3d right_from_world = config_.right_from_left * left_from_world;
  f.left = sensor(render_view(snap, config_.left, left_from_world, left_from_world.linear(), config_),
                  f.exposure_gain, config_, noise_);
  f.right = sensor(render_view(snap, config_.right, right_from_world, right_from_world.linear(), config_),
                   f.exposure_gain, config_, noise_);
  return f;
}

}  // namespace gk::sim
