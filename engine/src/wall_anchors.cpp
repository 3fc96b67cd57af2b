#include "wall_anchors.hpp"

#include "tfsi/geometry/lattice.hpp"

#include <cmath>
#include <cstdint>
#include <optional>

namespace tfsi::engine {

std::vector<double> make_wall_anchors(const config::WallSpec& wall, double d) {
  const double t = wall.thickness;
  config::Aabb box = config::bounding_box(*wall.fluid_region);
  for (int k = 0; k < 3; ++k) {
    box.min[k] -= t;
    box.max[k] += t;
  }
  if (wall.region) {
    const config::Aabb r = config::bounding_box(*wall.region);
    for (int k = 0; k < 3; ++k) {
      box.min[k] = std::max(box.min[k], r.min[k]);
      box.max[k] = std::min(box.max[k], r.max[k]);
    }
  }
  std::vector<double> out;
  if (box.empty()) return out;
  // Candidate lattice indices and the stencil of offsets within the thickness (on the same lattice).
  long lo[3], n[3];
  for (int k = 0; k < 3; ++k) {
    lo[k] = static_cast<long>(std::floor(box.min[k] / d - 0.5));
    n[k] = static_cast<long>(std::ceil(box.max[k] / d - 0.5)) - lo[k] + 1;
  }
  const long reach = static_cast<long>(std::floor(t / d + 1e-9));
  struct Offset { long i, j, k; };
  std::vector<Offset> stencil;
  for (long i = -reach; i <= reach; ++i)
    for (long j = -reach; j <= reach; ++j)
      for (long k = -reach; k <= reach; ++k)
        if ((i * i + j * j + k * k) * d * d <= t * t * (1 + 1e-12) && (i || j || k)) stencil.push_back({i, j, k});
  // Inside flags over the candidate block grown by the reach, so the stencil never leaves it.
  geometry::LatticeBlock block;
  block.spacing = d;
  for (int k = 0; k < 3; ++k) {
    block.first[k] = lo[k] - reach;
    block.count[k] = n[k] + 2 * reach;
  }
  const std::vector<std::uint8_t> inside = geometry::inside_flags(config::to_shape(*wall.fluid_region), block);
  auto at = [&](long i, long j, long k) { return block.at(i, j, k); };
  const std::optional<geometry::Shape> region =
      wall.region ? std::optional<geometry::Shape>(config::to_shape(*wall.region)) : std::nullopt;
  for (long i = reach; i < reach + n[0]; ++i)
    for (long j = reach; j < reach + n[1]; ++j)
      for (long k = reach; k < reach + n[2]; ++k) {
        if (inside[at(i, j, k)]) continue;
        const config::Vec3 p = block.point(i, j, k);
        if (region && !region->contains(p)) continue;
        bool near = false;
        for (const Offset& o : stencil)
          if (inside[at(i + o.i, j + o.j, k + o.k)]) {
            near = true;
            break;
          }
        if (near) out.insert(out.end(), p.begin(), p.end());
      }
  return out;
}

}  // namespace tfsi::engine
