#pragma once
// A uniform hash grid over 3D points for radius queries (cell = query radius), used by the contact set,
// the normal smoothing and the region growing. Indices are the caller's; the grid stores only them.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace gk::host {

class PointGrid {
 public:
  explicit PointGrid(double cell_m) : cell_(cell_m > 0.0 ? cell_m : 1e-3) {}

  double cell() const { return cell_; }
  void clear() { cells_.clear(); }

  void insert(std::uint32_t index, const Eigen::Vector3d& p) { cells_[key(p)].push_back(index); }
  // Removes index from the cell of p (p must be the position it was inserted with).
  void erase(std::uint32_t index, const Eigen::Vector3d& p) {
    auto it = cells_.find(key(p));
    if (it == cells_.end()) return;
    auto& v = it->second;
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (v[i] == index) {
        v[i] = v.back();
        v.pop_back();
        break;
      }
    }
    if (v.empty()) cells_.erase(it);
  }
  // Renames an index (after the caller moved an element), p its position.
  void rename(std::uint32_t from, std::uint32_t to, const Eigen::Vector3d& p) {
    auto it = cells_.find(key(p));
    if (it == cells_.end()) return;
    for (auto& i : it->second)
      if (i == from) i = to;
  }

  // Calls f(index) for every stored index in the 27 cells around p (a superset of the points within
  // one cell size of p; the caller checks the distance).
  template <typename F>
  void for_each_near(const Eigen::Vector3d& p, F&& f) const {
    const Eigen::Vector3i c = cell_of(p);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto it = cells_.find(pack(c + Eigen::Vector3i(dx, dy, dz)));
          if (it == cells_.end()) continue;
          for (std::uint32_t i : it->second) f(i);
        }
  }

 private:
  Eigen::Vector3i cell_of(const Eigen::Vector3d& p) const {
    return Eigen::Vector3i(static_cast<int>(std::floor(p.x() / cell_)),
                           static_cast<int>(std::floor(p.y() / cell_)),
                           static_cast<int>(std::floor(p.z() / cell_)));
  }
  static std::int64_t pack(const Eigen::Vector3i& c) {
    const auto u = [](int v) {
      return static_cast<std::int64_t>(static_cast<std::uint32_t>(v + (1 << 20)) & 0x1FFFFF);
    };
    return (u(c.x()) << 42) | (u(c.y()) << 21) | u(c.z());
  }
  std::int64_t key(const Eigen::Vector3d& p) const { return pack(cell_of(p)); }

  double cell_;
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> cells_;
};

}  // namespace gk::host
