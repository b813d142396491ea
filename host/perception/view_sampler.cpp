// Z-buffer rendering of a mesh into a depth image, then exact ray/triangle hits per pixel.
#include "host/perception/view_sampler.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "host/perception/random.hpp"

namespace gk::host {

PointCloud sample_view(const TriangleMesh& mesh, const DepthCamera& cam) {
  const Eigen::Vector3d fwd0 = cam.target - cam.position;
  if (!(fwd0.norm() > 0.0)) throw std::invalid_argument("sample_view: camera target equals its position");
  const Eigen::Vector3d fwd = fwd0.normalized();
  const Eigen::Vector3d right0 = fwd.cross(cam.up);
  if (!(right0.norm() > 1e-9))
    throw std::invalid_argument("sample_view: camera up is parallel to the view axis");
  if (cam.width <= 0 || cam.height <= 0 || !(cam.fov_y > 0.0) || !(cam.fov_y < 3.1)) {
    throw std::invalid_argument("sample_view: bad image size or field of view");
  }
  const Eigen::Vector3d right = right0.normalized();
  const Eigen::Vector3d down = fwd.cross(right);
  Eigen::Matrix3d R;  // world -> camera (x right, y down, z forward)
  R.row(0) = right.transpose();
  R.row(1) = down.transpose();
  R.row(2) = fwd.transpose();
  const double f = 0.5 * cam.height / std::tan(0.5 * cam.fov_y);
  const double cx = 0.5 * cam.width, cy = 0.5 * cam.height;
  const int W = cam.width, H = cam.height;

  Eigen::Matrix3Xd vc = R * (mesh.vertices.colwise() - cam.position);
  std::vector<float> zbuf(static_cast<std::size_t>(W) * static_cast<std::size_t>(H),
                          std::numeric_limits<float>::infinity());
  std::vector<int> tri(zbuf.size(), -1);
  for (Eigen::Index t = 0; t < mesh.triangles.cols(); ++t) {
    Eigen::Vector3d p[3];
    double sx[3], sy[3];
    bool ok = true;
    for (int k = 0; k < 3; ++k) {
      p[k] = vc.col(mesh.triangles(k, t));
      if (p[k].z() < cam.near_clip) ok = false;
      sx[k] = cx + f * p[k].x() / p[k].z();
      sy[k] = cy + f * p[k].y() / p[k].z();
    }
    if (!ok) continue;
    const double area = (sx[1] - sx[0]) * (sy[2] - sy[0]) - (sx[2] - sx[0]) * (sy[1] - sy[0]);
    if (std::abs(area) < 1e-12) continue;
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({sx[0], sx[1], sx[2]}))));
    const int x1 = std::min(W - 1, static_cast<int>(std::ceil(std::max({sx[0], sx[1], sx[2]}))));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({sy[0], sy[1], sy[2]}))));
    const int y1 = std::min(H - 1, static_cast<int>(std::ceil(std::max({sy[0], sy[1], sy[2]}))));
    const double iz[3] = {1.0 / p[0].z(), 1.0 / p[1].z(), 1.0 / p[2].z()};
    for (int y = y0; y <= y1; ++y) {
      const double py = y + 0.5;
      for (int x = x0; x <= x1; ++x) {
        const double px = x + 0.5;
        const double w0 = ((sx[1] - px) * (sy[2] - py) - (sx[2] - px) * (sy[1] - py)) / area;
        const double w1 = ((sx[2] - px) * (sy[0] - py) - (sx[0] - px) * (sy[2] - py)) / area;
        const double w2 = 1.0 - w0 - w1;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        const double z = 1.0 / (w0 * iz[0] + w1 * iz[1] + w2 * iz[2]);
        const std::size_t k =
            static_cast<std::size_t>(y) * static_cast<std::size_t>(W) + static_cast<std::size_t>(x);
        if (z < zbuf[k]) {
          zbuf[k] = static_cast<float>(z);
          tri[k] = static_cast<int>(t);
        }
      }
    }
  }
  Rng rng(cam.seed);
  std::vector<Eigen::Vector3d> pts;
  for (int y = 0; y < H; ++y) {
    for (int x = 0; x < W; ++x) {
      const std::size_t k =
          static_cast<std::size_t>(y) * static_cast<std::size_t>(W) + static_cast<std::size_t>(x);
      if (tri[k] < 0) continue;
      // Exact hit of the pixel ray with the winning triangle's plane (camera frame, origin at 0).
      const Eigen::Vector3d d = Eigen::Vector3d((x + 0.5 - cx) / f, (y + 0.5 - cy) / f, 1.0).normalized();
      const Eigen::Vector3d a = vc.col(mesh.triangles(0, tri[k]));
      const Eigen::Vector3d n =
          (vc.col(mesh.triangles(1, tri[k])) - a).cross(vc.col(mesh.triangles(2, tri[k])) - a);
      const double den = n.dot(d);
      double range = std::abs(den) > 1e-15 ? n.dot(a) / den : static_cast<double>(zbuf[k]) / d.z();
      if (!(range > 0.0) || range > cam.max_range) continue;
      if (cam.noise_sigma > 0.0) range += cam.noise_sigma * rng.normal();
      pts.push_back(cam.position + R.transpose() * (range * d));
    }
  }
  PointCloud out(3, static_cast<Eigen::Index>(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) out.col(static_cast<Eigen::Index>(i)) = pts[i];
  return out;
}

}  // namespace gk::host
