#include "scene_check.hpp"

#include "rigid_cloud.hpp"
#include "wall_anchors.hpp"
#include "tfsi/geometry/lattice.hpp"
#include "tfsi/geometry/nearest.hpp"
#include "tfsi/geometry/surface.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace tfsi::engine {

namespace {

std::optional<double> shape_volume(const config::ShapeSpec& s) {
  switch (s.type) {
    case config::ShapeType::Box: return (s.max[0] - s.min[0]) * (s.max[1] - s.min[1]) * (s.max[2] - s.min[2]);
    case config::ShapeType::Sphere: return 4.0 / 3.0 * M_PI * s.radius * s.radius * s.radius;
    case config::ShapeType::Cylinder:
      return M_PI * s.radius * s.radius * std::sqrt(s.axis[0] * s.axis[0] + s.axis[1] * s.axis[1] + s.axis[2] * s.axis[2]);
    case config::ShapeType::Surface: return s.surface->enclosed_volume();
    default: return std::nullopt;
  }
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// The body's particles outside the fluid, and how far the deepest lies beyond the fluid's lattice points.
void beyond_wall(const std::vector<double>& x, const config::WallSpec& w, double d, WallContact& c) {
  const geometry::Shape fluid = config::to_shape(*w.fluid_region);
  const std::size_t n = x.size() / 3;
  std::vector<std::uint8_t> in(n);
  fluid.contains(x.data(), n, in.data());
  std::vector<double> out;
  for (std::size_t p = 0; p < n; ++p)
    if (!in[p]) out.insert(out.end(), x.begin() + 3 * p, x.begin() + 3 * p + 3);
  c.beyond_wall = out.size() / 3;
  if (out.empty()) return;
  geometry::Aabb box{{HUGE_VAL, HUGE_VAL, HUGE_VAL}, {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL}};
  for (std::size_t p = 0; p < n; ++p)
    for (int k = 0; k < 3; ++k) {
      box.min[k] = std::min(box.min[k], x[3 * p + k] - 4 * d);
      box.max[k] = std::max(box.max[k], x[3 * p + k] + 4 * d);
    }
  const geometry::LatticeBlock block = geometry::covering_block(box, d);
  const std::vector<std::uint8_t> flags = geometry::inside_flags(fluid, block);
  std::vector<double> wet;
  for (long i = 0; i < block.count[0]; ++i)
    for (long j = 0; j < block.count[1]; ++j)
      for (long k = 0; k < block.count[2]; ++k)
        if (flags[block.at(i, j, k)]) {
          const geometry::Vec3 p = block.point(i, j, k);
          wet.insert(wet.end(), p.begin(), p.end());
        }
  const std::vector<double> dist = geometry::nearest_distances(out.data(), out.size() / 3, wet.data(), wet.size() / 3);
  c.depth = *std::max_element(dist.begin(), dist.end()) - 0.5 * d;  // the wall lies between the lattice points
}

}  // namespace

SceneCheck check_scene(const config::RunConfig& cfg) {
  SceneCheck out;
  const double d = cfg.particles.spacing;
  out.spacing = d;
  const RigidCloud cloud = make_rigid_cloud(cfg.bodies, d);
  std::vector<std::vector<double>> x(cfg.bodies.size());
  for (std::size_t p = 0; p < cloud.size(); ++p) {
    auto& xb = x[static_cast<std::size_t>(cloud.body[p])];
    xb.insert(xb.end(), cloud.x0.begin() + 3 * p, cloud.x0.begin() + 3 * p + 3);
  }
  std::vector<std::vector<double>> anchors;
  // Walls made of mesh patches need the mesh's faces (the engine checks them at start-up): left out here.
  for (const auto& w : cfg.walls) anchors.push_back(w.fluid_region ? make_wall_anchors(w, d) : std::vector<double>{});

  for (std::size_t b = 0; b < cfg.bodies.size(); ++b) {
    const config::BodySpec& body = cfg.bodies[b];
    BodyCheck r;
    r.name = body.name;
    r.kind = body.kind;
    r.particles = x[b].size() / 3;
    r.particle_volume = r.particles * d * d * d;
    r.shape_volume = shape_volume(body.shape);
    if (body.shape.type == config::ShapeType::Surface) r.surface_repairs = body.shape.surface->repairs().summary();
    if (r.particles == 0) out.warnings.push_back("body '" + body.name + "' holds no particle at d_p = " + fmt("%g", d) + " m");
    if (body.kind == config::BodyKind::Deformable && r.particles > 0)
      for (std::size_t w = 0; w < cfg.walls.size(); ++w) {
        if (!cfg.walls[w].fluid_region) continue;
        WallContact c;
        c.wall = cfg.walls[w].name;
        c.anchors = anchors[w].size() / 3;
        const std::vector<double> dist = geometry::nearest_distances(x[b].data(), r.particles, anchors[w].data(), c.anchors);
        c.nearest = *std::min_element(dist.begin(), dist.end());
        const double gap = c.nearest - d;
        beyond_wall(x[b], cfg.walls[w], d, c);
        const std::string who = "body '" + body.name + "' ";
        if (c.beyond_wall > 0)
          out.warnings.push_back(who + "pierces wall '" + c.wall + "': " + std::to_string(c.beyond_wall) + " of " +
                                 std::to_string(r.particles) + " particles lie outside its fluid_region, up to " +
                                 fmt("%.3g", c.depth) + " m (" + fmt("%.2g", c.depth / d) + " d_p) beyond the wall");
        else if (c.anchors > 0 && c.nearest > std::sqrt(3.0) * d * (1 + 1e-9))  // no cuboids touch, not even at a corner
          out.warnings.push_back(who + "floats free of wall '" + c.wall + "': a gap of " + fmt("%.3g", gap) + " m (" +
                                 fmt("%.2g", gap / d) + " d_p) between its particles and the nearest anchor" +
                                 (c.nearest > cfg.particles.horizon() ? "; beyond the horizon, no adhesive bond forms"
                                                                      : ""));
        r.walls.push_back(c);
      }
    out.bodies.push_back(std::move(r));
  }
  return out;
}

std::string format_scene_check(const SceneCheck& s) {
  std::string t;
  for (const BodyCheck& b : s.bodies) {
    t += "  body '" + b.name + "' (" + config::to_string(b.kind) + "): " + std::to_string(b.particles) +
         " particles, volume " + fmt("%.4g", b.particle_volume) + " m^3";
    if (b.shape_volume && *b.shape_volume > 0)
      t += " = " + fmt("%.4f", b.particle_volume / *b.shape_volume) + " x the shape's " + fmt("%.4g", *b.shape_volume) + " m^3";
    if (!b.surface_repairs.empty()) t += "; surface repairs: " + b.surface_repairs;
    t += "\n";
    for (const WallContact& c : b.walls) {
      t += "    wall '" + c.wall + "': " + std::to_string(c.anchors) + " anchors, ";
      t += c.anchors == 0 ? std::string("none near the body")
                          : "the nearest " + fmt("%.3g", c.nearest / s.spacing) + " d_p from the body";
      t += c.beyond_wall ? ", " + std::to_string(c.beyond_wall) + " particles beyond the wall\n" : ", none beyond the wall\n";
    }
  }
  for (const std::string& w : s.warnings) t += "warning: " + w + "\n";
  return t;
}

}  // namespace tfsi::engine
