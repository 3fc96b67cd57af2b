#include "tfsi/geometry/lattice.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace tfsi::geometry {

LatticeBlock covering_block(const Aabb& box, double spacing, const Vec3& origin) {
  if (!(spacing > 0.0)) throw std::invalid_argument("lattice: the spacing must be > 0");
  LatticeBlock b;
  b.spacing = spacing;
  b.origin = origin;
  if (box.empty()) return b;
  for (int k = 0; k < 3; ++k) {
    b.first[k] = static_cast<long>(std::floor((box.min[k] - origin[k]) / spacing)) - 1;
    b.count[k] = static_cast<long>(std::ceil((box.max[k] - origin[k]) / spacing)) + 1 - b.first[k] + 1;
  }
  return b;
}

namespace {
// Calls f(i, flags, xyz) for each plane i of the block, flags[j * count[2] + k] telling whether (i, j, k),
// at xyz[3 (j * count[2] + k)], is inside; stops when f returns false.
template <class F>
void for_each_plane(const Shape& shape, const LatticeBlock& b, F&& f) {
  const std::size_t plane = static_cast<std::size_t>(b.count[1] * b.count[2]);
  std::vector<double> xyz(3 * plane);
  std::vector<std::uint8_t> flags(plane);
  for (long i = 0; i < b.count[0]; ++i) {
    for (long j = 0; j < b.count[1]; ++j)
      for (long k = 0; k < b.count[2]; ++k) {
        const Vec3 p = b.point(i, j, k);
        std::copy(p.begin(), p.end(), xyz.begin() + 3 * (j * b.count[2] + k));
      }
    shape.contains(xyz.data(), plane, flags.data());
    if (!f(i, flags, xyz)) return;
  }
}

std::uint64_t spread(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}
}  // namespace

std::vector<std::uint8_t> inside_flags(const Shape& shape, const LatticeBlock& b) {
  std::vector<std::uint8_t> inside(b.size());
  for_each_plane(shape, b, [&](long i, const std::vector<std::uint8_t>& flags, const std::vector<double>&) {
    std::copy(flags.begin(), flags.end(), inside.begin() + static_cast<std::ptrdiff_t>(b.at(i, 0, 0)));
    return true;
  });
  return inside;
}

bool holds_lattice_point(const Shape& shape, double spacing, const Vec3& origin) {
  bool found = false;
  for_each_plane(shape, covering_block(shape.bounding_box(), spacing, origin),
                 [&](long, const std::vector<std::uint8_t>& flags, const std::vector<double>&) {
                   found = std::find(flags.begin(), flags.end(), std::uint8_t{1}) != flags.end();
                   return !found;
                 });
  return found;
}

std::vector<double> lattice_points(const Shape& shape, double spacing, const Vec3& origin, LatticeOrder order) {
  const LatticeBlock b = covering_block(shape.bounding_box(), spacing, origin);
  std::vector<double> out;
  if (order == LatticeOrder::Lexicographic) {
    for_each_plane(shape, b, [&](long, const std::vector<std::uint8_t>& flags, const std::vector<double>& xyz) {
      for (std::size_t q = 0; q < flags.size(); ++q)
        if (flags[q]) out.insert(out.end(), xyz.begin() + 3 * q, xyz.begin() + 3 * q + 3);
      return true;
    });
    return out;
  }
  std::vector<std::pair<std::uint64_t, std::size_t>> keyed;  // Morton key, index into `all`
  std::vector<double> all;
  for_each_plane(shape, b, [&](long i, const std::vector<std::uint8_t>& flags, const std::vector<double>& xyz) {
    for (long j = 0; j < b.count[1]; ++j)
      for (long k = 0; k < b.count[2]; ++k) {
        const std::size_t q = static_cast<std::size_t>(j * b.count[2] + k);
        if (!flags[q]) continue;
        const std::uint64_t key = spread(static_cast<std::uint64_t>(i)) | spread(static_cast<std::uint64_t>(j)) << 1 |
                                  spread(static_cast<std::uint64_t>(k)) << 2;
        keyed.push_back({key, all.size() / 3});
        all.insert(all.end(), xyz.begin() + 3 * q, xyz.begin() + 3 * q + 3);
      }
    return true;
  });
  std::sort(keyed.begin(), keyed.end(), [](const auto& a, const auto& c) { return a.first < c.first; });
  out.reserve(all.size());
  for (const auto& kp : keyed) out.insert(out.end(), all.begin() + 3 * kp.second, all.begin() + 3 * kp.second + 3);
  return out;
}

}  // namespace tfsi::geometry
