#include "estimate.hpp"

#include <algorithm>
#include <cmath>

namespace tfsi::engine {

namespace {

using config::Aabb;
using config::LatticeWalk;
using config::ShapeSpec;
using config::Vec3;

struct Offset {
  int i, j, k;
  double len;  // |offset| in units of d
};

// Sum of f over the lattice points of a box, each visited point weighted by what it stands for.
template <class F>
double walk_sum(const Aabb& box, double d, double budget, bool& exact, F f) {
  const LatticeWalk w = config::lattice_walk(box, d, budget);
  if (w.empty()) return 0.0;
  exact = exact && w.exact();
  double s = 0.0;
  for (double a = 0; a < w.m[0]; ++a)
    for (double b = 0; b < w.m[1]; ++b)
      for (double c = 0; c < w.m[2]; ++c) s += f(w.point(a, b, c));
  return s * w.weight();
}

// Family offsets of pd::Model: 0 < |o| < ratio (to 1e-10 relative), in lattice units.
std::vector<Offset> family_offsets(double ratio) {
  std::vector<Offset> o;
  const int r = static_cast<int>(std::ceil(ratio));
  for (int i = -r; i <= r; ++i)
    for (int j = -r; j <= r; ++j)
      for (int k = -r; k <= r; ++k) {
        const double l2 = i * i + j * j + k * k;
        if (l2 > 0 && l2 < ratio * ratio * (1.0 - 1e-10)) o.push_back({i, j, k, std::sqrt(l2)});
      }
  return o;
}

// The stencil of make_wall_anchors: nonzero offsets within the wall thickness t (lattice units t / d).
std::vector<Offset> wall_stencil(double t_over_d) {
  std::vector<Offset> o;
  const int reach = static_cast<int>(std::floor(t_over_d + 1e-9));
  for (int i = -reach; i <= reach; ++i)
    for (int j = -reach; j <= reach; ++j)
      for (int k = -reach; k <= reach; ++k) {
        const double l2 = i * i + j * j + k * k;
        if (l2 > 0 && l2 <= t_over_d * t_over_d * (1 + 1e-12)) o.push_back({i, j, k, std::sqrt(l2)});
      }
  return o;
}

Vec3 shifted(const Vec3& p, const Offset& o, double d) { return {p[0] + o.i * d, p[1] + o.j * d, p[2] + o.k * d}; }

// Is the lattice point q an anchor of the wall (make_wall_anchors)? `near_known`: q is known to lie within
// the thickness of a lattice point inside the fluid region (saves the stencil search).
bool is_anchor(const config::WallSpec& w, const std::vector<Offset>& stencil, double d, const Vec3& q,
               bool near_known) {
  if (config::contains(*w.fluid_region, q)) return false;
  if (w.region && !config::contains(*w.region, q)) return false;
  if (near_known) return true;
  for (const Offset& o : stencil)
    if (config::contains(*w.fluid_region, shifted(q, o, d))) return true;
  return false;
}

Aabb anchor_box(const config::WallSpec& w) {
  Aabb box = config::bounding_box(*w.fluid_region);
  for (int k = 0; k < 3; ++k) {
    box.min[k] -= w.thickness;
    box.max[k] += w.thickness;
  }
  if (w.region) {
    const Aabb r = config::bounding_box(*w.region);
    for (int k = 0; k < 3; ++k) {
      box.min[k] = std::max(box.min[k], r.min[k]);
      box.max[k] = std::min(box.max[k], r.max[k]);
    }
  }
  return box;
}

// Boundary included, to round-off: box faces often fall on lattice points.
bool in_box(const Aabb& b, const Vec3& p, double tol) {
  for (int k = 0; k < 3; ++k)
    if (p[k] < b.min[k] - tol || p[k] > b.max[k] + tol) return false;
  return true;
}

// A voxel is kept by the pMesh when its fluid fraction (from the cells' bounding boxes) is at least 1/2; at a
// curved wall that holds for voxels wholly inside the fluid, not for those the wall cuts: the centres of all six
// faces of the voxel at p must lie in a wall's fluid region.
bool voxel_in_fluid(const std::vector<config::WallSpec>& walls, const Vec3& p, double d) {
  if (walls.empty()) return true;
  for (int k = 0; k < 3; ++k)
    for (double side : {-0.5, 0.5}) {
      Vec3 q = p;
      q[k] += side * d;
      if (std::none_of(walls.begin(), walls.end(), [&](const auto& w) { return config::contains(*w.fluid_region, q); }))
        return false;
    }
  return true;
}

}  // namespace

namespace {

// Per body its particles (the lattice points inside its shape), and the box of their centres.
std::vector<Aabb> count_particles(const config::RunConfig& cfg, const EstimateOptions& opt, SceneEstimate& s) {
  const double d = cfg.particles.spacing;
  std::vector<Aabb> centres;
  for (const auto& b : cfg.bodies) {
    BodyEstimate e{b.name, 0.0, true};
    Aabb c;
    c.min.fill(INFINITY);
    c.max.fill(-INFINITY);
    e.particles = walk_sum(config::bounding_box(b.shape), d, opt.scan_points, e.exact, [&](const Vec3& p) {
      if (!config::contains(b.shape, p)) return 0.0;
      for (int k = 0; k < 3; ++k) {
        c.min[k] = std::min(c.min[k], p[k]);
        c.max[k] = std::max(c.max[k], p[k]);
      }
      return 1.0;
    });
    centres.push_back(c);
    s.exact = s.exact && e.exact;
    s.particles += e.particles;
    (b.kind == config::BodyKind::Deformable ? s.deformable_particles : s.rigid_particles) += e.particles;
    s.bodies.push_back(e);
  }
  return centres;
}

// Bonds among all deformable particles (one PD model), and adhesive bonds to the anchors of every wall.
void count_bonds(const config::RunConfig& cfg, const std::vector<const ShapeSpec*>& deformable,
                 const std::vector<std::vector<Offset>>& stencils, const EstimateOptions& opt, SceneEstimate& s) {
  const double d = cfg.particles.spacing;
  const std::vector<Offset> family = family_offsets(cfg.particles.horizon_ratio);
  s.family_size = static_cast<double>(family.size());
  auto deformable_at = [&](const Vec3& q) {
    double n = 0;
    for (const ShapeSpec* sh : deformable) n += config::contains(*sh, q) ? 1.0 : 0.0;
    return n;
  };
  for (const ShapeSpec* sh : deformable) {
    const double budget = opt.family_points / std::max<double>(1.0, static_cast<double>(family.size()));
    bool exact = true;
    s.bonds += walk_sum(config::bounding_box(*sh), d, budget, exact, [&](const Vec3& p) {
      if (!config::contains(*sh, p)) return 0.0;
      double n = 0;
      for (const Offset& o : family) n += deformable_at(shifted(p, o, d));
      return n;
    });
    if (!cfg.walls.empty()) {
      s.adhesive_bonds += walk_sum(config::bounding_box(*sh), d, budget, exact, [&](const Vec3& p) {
        if (!config::contains(*sh, p)) return 0.0;
        double n = 0;
        for (std::size_t w = 0; w < cfg.walls.size(); ++w) {
          const config::WallSpec& wall = cfg.walls[w];
          const bool p_in_fluid = config::contains(*wall.fluid_region, p);
          for (const Offset& o : family)
            n += is_anchor(wall, stencils[w], d, shifted(p, o, d), p_in_fluid && o.len * d <= wall.thickness) ? 1.0 : 0.0;
        }
        return n;
      });
    }
    s.exact = s.exact && exact;
  }
}

void count_anchors(const config::RunConfig& cfg, const std::vector<std::vector<Offset>>& stencils,
                   const EstimateOptions& opt, SceneEstimate& s) {
  const double d = cfg.particles.spacing;
  for (std::size_t w = 0; w < cfg.walls.size(); ++w) {
    const config::WallSpec& wall = cfg.walls[w];
    const Aabb box = anchor_box(wall);
    const double budget = opt.family_points / std::max<double>(1.0, static_cast<double>(stencils[w].size()));
    s.anchors += walk_sum(box, d, budget, s.exact, [&](const Vec3& q) { return is_anchor(wall, stencils[w], d, q, false) ? 1.0 : 0.0; });
    const LatticeWalk lw = config::lattice_walk(box, d, 1.0);
    const double reach = std::floor(wall.thickness / d + 1e-9);
    if (!lw.empty()) s.anchor_scan_points += (lw.n[0] + 2 * reach) * (lw.n[1] + 2 * reach) * (lw.n[2] + 2 * reach);
  }
}

// pMesh voxels: lattice points of the active boxes (particle cuboids grown by the margin, and by half a cell: the
// exchanged cells are whole cells overlapping a box) that lie in the fluid: inside the domain's box when known,
// and wholly inside a wall's fluid region when there are walls.
void count_voxels(const config::RunConfig& cfg, const std::vector<Aabb>& centres, const EstimateOptions& opt,
                  SceneEstimate& s) {
  const double d = cfg.particles.spacing;
  const double h = opt.cell_size > 0 ? opt.cell_size : d;
  const double grow = 0.5 * d + cfg.coupling.active_margin + 0.5 * h;
  std::vector<Aabb> active;
  Aabb all;
  all.min.fill(INFINITY);
  all.max.fill(-INFINITY);
  for (const Aabb& c : centres) {
    if (c.empty()) continue;
    Aabb a;
    for (int k = 0; k < 3; ++k) {
      a.min[k] = c.min[k] - grow;
      a.max[k] = c.max[k] + grow;
      if (opt.domain) {
        a.min[k] = std::max(a.min[k], opt.domain->min[k]);
        a.max[k] = std::min(a.max[k], opt.domain->max[k]);
      }
      all.min[k] = std::min(all.min[k], a.min[k]);
      all.max[k] = std::max(all.max[k], a.max[k]);
    }
    if (!a.empty()) active.push_back(a);
  }
  if (!active.empty()) {
    s.voxels = walk_sum(all, d, opt.scan_points, s.exact, [&](const Vec3& p) {
      if (std::none_of(active.begin(), active.end(), [&](const Aabb& a) { return in_box(a, p, 1e-6 * d); })) return 0.0;
      return voxel_in_fluid(cfg.walls, p, d) ? 1.0 : 0.0;
    });
  }
  s.cells = s.voxels * std::pow(d / h, 3);
}

}  // namespace

SceneEstimate estimate_scene(const config::RunConfig& full, const EstimateOptions& opt) {
  // Walls given by mesh patches need the mesh's faces: their anchors are not estimated here (see patch_walls).
  config::RunConfig cfg = full;
  cfg.walls.clear();
  for (const auto& w : full.walls)
    if (w.fluid_region) cfg.walls.push_back(w);
  SceneEstimate s;
  for (const auto& w : full.walls)
    if (!w.fluid_region) s.patch_walls.push_back(w.name);
  std::vector<const ShapeSpec*> deformable;
  for (const auto& b : cfg.bodies)
    if (b.kind == config::BodyKind::Deformable) deformable.push_back(&b.shape);
  const std::vector<Aabb> centres = count_particles(cfg, opt, s);
  std::vector<std::vector<Offset>> stencils;
  for (const auto& w : cfg.walls) stencils.push_back(wall_stencil(w.thickness / cfg.particles.spacing));
  count_bonds(cfg, deformable, stencils, opt, s);
  if (!deformable.empty()) count_anchors(cfg, stencils, opt, s);  // the engine ignores walls without one
  count_voxels(cfg, centres, opt, s);
  return s;
}

// Bytes per item: the element sizes of the containers the engine fills for it, with the slack of
// push_back growth (x 1.5 on average, up to 2) where they grow so. kFixed is the engine's resident size
// with no scene (MPI, HDF5, the libraries), measured on the skeleton case.
namespace bytes {
constexpr double kFixed = 30e6;
// Every rank, per particle of the scene: make_rigid_cloud (id, body, x0 grown; x, v), the copies split into
// rigid and deformable, and for deformable ones the global positions of pd_mpi and the output gathers.
constexpr double kGlobalParticle = 120, kGlobalRigid = 120, kGlobalDeformable = 200;
// Per particle a rank owns: rigid clouds (current state, the pMesh stencil of its cuboid); PD particles
// (pd::Model's ~80 doubles per particle: state, materials, K, F, P, kernels; plus the coupling's arrays).
constexpr double kLocalRigid = 340, kLocalDeformable = 1100;
// Per bond (neighbour int32, w V, 1/|xi|, mu; the neighbour list grown), and rank 0's gathered checkpoint
// copy (global neighbour id and factor).
constexpr double kBond = 40, kBondCheckpoint = 48;
// Per anchor, on every rank (position, volume, collision cell list, the builder's copies); per adhesive
// bond as per bond; per lattice point flagged while building the anchors (1 byte).
constexpr double kAnchor = 100, kAdhesiveBond = 32, kAnchorScan = 1;
// Per pMesh voxel (ids, fractions, window, the weights (38) both ways, the transferred fields) and per
// exchanged cell (geometry message, its copies, velocity and solid messages).
constexpr double kVoxel = 420, kCell = 400;
}  // namespace bytes

MemoryEstimate estimate_memory(const SceneEstimate& s, int ranks) {
  const double m = std::max(1, ranks);
  // Ghosts of pd_mpi: every particle within 2 delta of a slab; at most the whole body on each rank.
  const double ghost = std::min(1.0, 1.0 / m + (m > 1 ? 0.2 : 0.0));
  MemoryEstimate e;
  e.replicated = bytes::kFixed + bytes::kGlobalParticle * s.particles + bytes::kGlobalRigid * s.rigid_particles +
                 bytes::kGlobalDeformable * s.deformable_particles + bytes::kAnchor * s.anchors +
                 bytes::kAnchorScan * s.anchor_scan_points;
  const double local = bytes::kLocalRigid * s.rigid_particles / m +
                       ghost * (bytes::kLocalDeformable * s.deformable_particles + bytes::kBond * s.bonds +
                                bytes::kAdhesiveBond * s.adhesive_bonds) +
                       (bytes::kVoxel * s.voxels + bytes::kCell * s.cells) / m;
  const double checkpoint = bytes::kBondCheckpoint * (s.bonds + s.adhesive_bonds);  // rank 0 only
  e.per_rank = e.replicated + local + checkpoint;
  e.total = m * (e.replicated + local) + checkpoint;
  return e;
}

config::RunConfig with_spacing(const config::RunConfig& cfg, double d) {
  config::RunConfig c = cfg;
  c.particles.spacing = d;
  if (c.coupling.active_margin_derived) c.coupling.active_margin = 2.0 * d;
  for (auto& w : c.walls)
    if (w.thickness_derived) w.thickness = c.particles.horizon();
  return c;
}

double spacing_that_fits(const config::RunConfig& cfg, double limit, const EstimateOptions& opt) {
  EstimateOptions quick = opt;
  quick.scan_points = std::min(opt.scan_points, 2e5);
  quick.family_points = std::min(opt.family_points, 2e6);
  auto total = [&](double d) { return estimate_memory(estimate_scene(with_spacing(cfg, d), quick), opt.engine_ranks).total; };
  double d = cfg.particles.spacing;
  if (total(d) <= limit) return d;
  // Everything but the fixed part scales as d^-3: start there, then widen by 2 % steps until it fits.
  const double fixed = opt.engine_ranks * bytes::kFixed;
  if (limit <= fixed) return 0.0;
  d *= std::cbrt((total(d) - fixed) / (limit - fixed));
  for (int i = 0; i < 200 && total(d) > limit; ++i) d *= 1.02;
  return total(d) <= limit ? d : 0.0;
}

}  // namespace tfsi::engine
