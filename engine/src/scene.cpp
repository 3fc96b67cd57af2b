#include "scene.hpp"

#include "domain_exits.hpp"
#include "pd_material.hpp"
#include "wall_anchors.hpp"
#include "tfsi/geometry/wall_layer.hpp"
#include "tfsi/coupling/protocol.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <optional>
#include <set>
#include <string>

namespace tfsi::engine {

Scene::Scene(const config::RunConfig& cfg, MPI_Comm app, double start_time, const FluidBoundary& boundary)
    : cfg_(cfg), app_(app) {
  int size = 1;
  MPI_Comm_rank(app_, &rank_);
  MPI_Comm_size(app_, &size);
  const RigidCloud all = make_rigid_cloud(cfg_.bodies, cfg_.particles.spacing);
  if (all.size() == 0)
    coupling::abort_job("tfsi engine", "the bodies of " + cfg_.source_file + " hold no particle at spacing " +
                                           std::to_string(cfg_.particles.spacing) + " m (shapes smaller than d_p?)",
                        2);
  n_global_ = all.size();
  free_per_body_.assign(cfg_.bodies.size(), 0);
  all_static_ = true;
  for (const auto& b : cfg_.bodies) all_static_ = all_static_ && b.kind == config::BodyKind::Static;
  // Static and prescribed particles: slabs of equal count. Deformable ones: one distributed PD model.
  RigidCloud rigid;
  rigid.spacing = all.spacing;
  std::vector<double> x_def;
  for (std::size_t p = 0; p < all.size(); ++p) {
    if (cfg_.bodies[all.body[p]].kind == config::BodyKind::Deformable) {
      x_def.insert(x_def.end(), all.x0.begin() + 3 * p, all.x0.begin() + 3 * p + 3);
      def_body_.push_back(all.body[p]);
      def_id_.push_back(all.id[p]);
      continue;
    }
    rigid.id.push_back(all.id[p]);
    rigid.body.push_back(all.body[p]);
    rigid.x0.insert(rigid.x0.end(), all.x0.begin() + 3 * p, all.x0.begin() + 3 * p + 3);
  }
  rigid.x = rigid.x0;
  rigid.v.assign(rigid.x0.size(), 0.0);
  cloud_ = partition_slabs(rigid, rank_, size);
  set_prescribed_velocity(cloud_, cfg_.bodies, start_time);
  if (!x_def.empty()) make_pd_model(x_def, boundary);
  if (!cfg_.walls.empty() && !pd_ && rank_ == 0)
    std::printf("[tfsi engine] walls ignored: no deformable body to anchor or collide\n");
  // The coupled view's membership: the rigid slab, then the owned PD particles in local order.
  solid_.id = cloud_.id;
  solid_.body = cloud_.body;
  if (pd_) {
    const auto& owned = pd_->owned();
    for (std::size_t i = 0; i < pd_->local().size(); ++i) {
      if (!owned[i]) continue;
      const std::size_t g = static_cast<std::size_t>(pd_->global_ids()[i]);
      solid_.id.push_back(def_id_[g]);
      solid_.body.push_back(def_body_[g]);
      pd_index_.push_back(i);
    }
  }
  refresh();
  if (rank_ == 0)
    std::printf("[tfsi engine] %zu particles of %g m in %zu bod%s: %zu static/prescribed (no PD), %zu deformable "
                "(NOSB-PD, horizon %g d_p)\n",
                n_global_, cfg_.particles.spacing, cfg_.bodies.size(), cfg_.bodies.size() == 1 ? "y" : "ies",
                rigid.size(), x_def.size() / 3, cfg_.particles.horizon_ratio);
}

// The deformable bodies as one distributed NOSB-PD model: per-particle materials (body, then regions),
// clamped particles held at rest, and the wall anchors with their adhesive bonds (46)-(49).
// A wall's anchors: from its analytic fluid_region, or from the faces of its mesh patches (the lattice points beyond
// them within the thickness), in either case only inside its region when given. The same on every rank.
std::vector<double> Scene::anchors_of(const config::WallSpec& w, const FluidBoundary& boundary) const {
  if (w.fluid_region) return make_wall_anchors(w, cfg_.particles.spacing);
  std::vector<std::string> unknown;
  const std::vector<double> triangles = boundary.triangles_of(w.patches, unknown);
  const std::string where = cfg_.source_file + ": wall '" + w.name + "': patches: ";
  if (!unknown.empty())
    coupling::abort_job("tfsi engine", where + "the fluid mesh has no wall patch '" + unknown[0] +
                                           "' (its wall patches: " + boundary.wall_patch_list() + ")",
                        2);
  std::vector<double> a;
  try {
    a = geometry::lattice_points_beyond_wall(triangles, cfg_.particles.spacing, w.thickness);
  } catch (const std::exception& e) {
    coupling::abort_job("tfsi engine", where + "cannot tell the fluid side of these faces: " + e.what(), 2);
  }
  // Not in the mouths of the openings (the faces' layer wraps round the inlets' and outlets' rims), and only in the
  // wall's region when it has one.
  std::optional<geometry::Shape> region;
  if (w.region) region = config::to_shape(*w.region);
  std::vector<double> kept;
  for (std::size_t k = 0; k + 3 <= a.size(); k += 3) {
    if (beyond_an_opening(boundary, &a[k], w.thickness)) continue;
    if (region && !region->contains(config::Vec3{a[k], a[k + 1], a[k + 2]})) continue;
    kept.insert(kept.end(), a.begin() + static_cast<long>(k), a.begin() + static_cast<long>(k) + 3);
  }
  return kept;
}

void Scene::make_pd_model(const std::vector<double>& x_def, const FluidBoundary& boundary) {
  pd_ = std::make_unique<pd_mpi::DistributedModel>(app_, x_def, pd_options(cfg_),
                                                   pd_material(cfg_.bodies[def_body_[0]].material));
  assign_materials();
  anchors_ = make_anchors(x_def, boundary);
  if (!anchors_.empty()) pd_->local().add_anchors(anchors_, std::pow(cfg_.particles.spacing, 3));
  tally();
}

// Per particle the material of its body, or of the last of its regions that holds it; clamped particles at rest.
void Scene::assign_materials() {
  pd::Model& m = pd_->local();
  region_.assign(m.size(), 0.0);
  // Each body's region and clamp shapes, built once.
  std::vector<std::vector<geometry::Shape>> regions(cfg_.bodies.size());
  std::vector<std::optional<geometry::Shape>> clamps(cfg_.bodies.size());
  for (std::size_t b = 0; b < cfg_.bodies.size(); ++b) {
    for (const auto& r : cfg_.bodies[b].regions) regions[b].push_back(config::to_shape(r.shape));
    if (cfg_.bodies[b].clamp) clamps[b] = config::to_shape(*cfg_.bodies[b].clamp);
  }
  std::vector<std::size_t> clamped;
  for (std::size_t i = 0; i < m.size(); ++i) {
    const std::size_t body = static_cast<std::size_t>(def_body_[static_cast<std::size_t>(pd_->global_ids()[i])]);
    const config::BodySpec& b = cfg_.bodies[body];
    const config::Vec3 x{m.reference_positions()[3 * i], m.reference_positions()[3 * i + 1],
                         m.reference_positions()[3 * i + 2]};
    const config::MaterialSpec* mat = &b.material;
    for (std::size_t r = 0; r < b.regions.size(); ++r)
      if (regions[body][r].contains(x)) {
        mat = &b.regions[r].material;
        region_[i] = static_cast<double>(r + 1);
      }
    m.set_material(i, pd_material(*mat));
    if (clamps[body] && clamps[body]->contains(x)) clamped.push_back(i);
  }
  if (!clamped.empty()) m.set_prescribed(clamped, [](double, const pd::Vec3&) { return pd::Vec3{0.0, 0.0, 0.0}; });
}

// Every wall's anchors, in the order of the walls, without those on a lattice site a deformable particle holds
// (a body that reaches past the wall, e.g. a clot shape beyond a mesh's faceted wall): an anchor on a particle
// would blow it away.
std::vector<double> Scene::make_anchors(const std::vector<double>& x_def, const FluidBoundary& boundary) const {
  const double d = cfg_.particles.spacing;
  const auto site = [d](const double* x) {
    std::array<long, 3> ijk;
    for (int k = 0; k < 3; ++k) ijk[k] = std::lround(x[k] / d - 0.5);
    return ijk;
  };
  std::set<std::array<long, 3>> occupied;
  for (std::size_t p = 0; p + 3 <= x_def.size(); p += 3) occupied.insert(site(&x_def[p]));
  std::vector<double> anchors;
  for (const auto& w : cfg_.walls) {
    const std::vector<double> a = anchors_of(w, boundary);
    std::size_t kept = 0;
    for (std::size_t k = 0; k + 3 <= a.size(); k += 3) {
      if (occupied.count(site(&a[k]))) continue;
      anchors.insert(anchors.end(), a.begin() + static_cast<long>(k), a.begin() + static_cast<long>(k) + 3);
      ++kept;
    }
    if (rank_ != 0) continue;
    if (kept < a.size() / 3)
      std::printf("[tfsi engine] warning: wall '%s': %zu anchor site(s) hold particles of a deformable body (it "
                  "reaches past the wall): those anchors are left out\n",
                  w.name.c_str(), a.size() / 3 - kept);
    std::printf("[tfsi engine] wall '%s': %zu anchor particles (layer %g m)\n", w.name.c_str(), kept, w.thickness);
  }
  return anchors;
}

// Clamped and wall particles, the deformable bodies' mass and free particles (all ranks).
void Scene::tally() {
  const pd::Model& m = pd_->local();
  long counts[2] = {0, 0}, global[2];
  double mass = 0.0;
  const std::size_t nb = cfg_.bodies.size();
  std::vector<long> free_local(nb, 0), wall_local(nb, 0), wall_global(nb, 0);
  for (std::size_t i = 0; i < m.size(); ++i) {
    if (!pd_->owned()[i]) continue;
    const std::size_t b = static_cast<std::size_t>(def_body_[static_cast<std::size_t>(pd_->global_ids()[i])]);
    counts[0] += m.is_prescribed(i) ? 1 : 0;
    counts[1] += m.wall_fraction(i) > 0.0 ? 1 : 0;
    wall_local[b] += m.wall_fraction(i) > 0.0 ? 1 : 0;
    mass += m.material(i).rho * m.volumes()[i];
    if (!m.is_prescribed(i)) ++free_local[b];
  }
  MPI_Allreduce(wall_local.data(), wall_global.data(), static_cast<int>(nb), MPI_LONG, MPI_SUM, app_);
  // A deformable, adhering body with no particle within the horizon of an anchor floats free of every wall.
  for (std::size_t b = 0; b < nb && rank_ == 0 && !anchors_.empty(); ++b)
    if (cfg_.bodies[b].kind == config::BodyKind::Deformable && cfg_.bodies[b].material.adhesion > 0 && wall_global[b] == 0)
      std::printf("[tfsi engine] warning: body '%s' adheres to no wall: none of its particles lies within the horizon "
                  "(%g m) of an anchor; it floats free (move it onto the wall, or check walls[])\n",
                  cfg_.bodies[b].name.c_str(), cfg_.particles.horizon());
  MPI_Allreduce(counts, global, 2, MPI_LONG, MPI_SUM, app_);
  MPI_Allreduce(&mass, &pd_mass_, 1, MPI_DOUBLE, MPI_SUM, app_);
  free_per_body_.assign(cfg_.bodies.size(), 0);
  MPI_Allreduce(free_local.data(), free_per_body_.data(), static_cast<int>(free_local.size()), MPI_LONG, MPI_SUM, app_);
  has_walls_ = global[1] > 0;
  if (rank_ == 0 && (global[0] > 0 || !anchors_.empty()))
    std::printf("[tfsi engine] deformable: %ld clamped particles, %ld wall particles (adhesive bonds on rank 0: "
                "%zu)\n",
                global[0], global[1], m.num_adhesive_bonds());
}

void Scene::refresh() {
  const std::size_t n0 = cloud_.size(), n = n0 + pd_index_.size();
  solid_.x.resize(3 * n);
  solid_.v.resize(3 * n);
  solid_.damage.assign(n, 0.0);
  solid_.surface_damage.assign(n, 0.0);
  std::copy(cloud_.x.begin(), cloud_.x.end(), solid_.x.begin());
  std::copy(cloud_.v.begin(), cloud_.v.end(), solid_.v.begin());
  if (!pd_) return;
  const pd::Model& m = pd_->local();
  for (std::size_t k = 0; k < pd_index_.size(); ++k) {
    const std::size_t i = pd_index_[k], q = n0 + k;
    for (int a = 0; a < 3; ++a) {
      solid_.x[3 * q + a] = m.positions()[3 * i + a];
      solid_.v[3 * q + a] = m.velocities()[3 * i + a];
    }
    solid_.damage[q] = m.damage()[i];
    const double f = m.wall_fraction(i);  // d_G(x_P) reaches f once P is fully detached
    solid_.surface_damage[q] = f > 0.0 ? m.surface_damage()[i] / f : 0.0;
  }
}

void Scene::advance_prescribed(double t, double dt) { engine::advance_prescribed(cloud_, cfg_.bodies, t, dt); }

int Scene::advance_pd(const double* target, double coeff, double dt) {
  if (!pd_) return 0;
  pd::Model& m = pd_->local();
  // Ghosts and uncoupled particles: no drag (their target is their own velocity, their coefficient 0).
  drag_target_.assign(m.velocities(), m.velocities() + 3 * m.size());
  drag_coeff_.assign(m.size(), 0.0);
  const std::size_t n0 = cloud_.size();
  for (std::size_t k = 0; k < pd_index_.size(); ++k) {
    const std::size_t i = pd_index_[k];
    for (int a = 0; a < 3; ++a) drag_target_[3 * i + a] = target[3 * (n0 + k) + a];
    drag_coeff_[i] = coeff;
  }
  m.set_drag(drag_target_.data(), drag_coeff_.data());
  return pd_->advance(dt);
}

std::vector<std::size_t> Scene::retire(const std::vector<char>& keep) {
  const std::size_t n0 = cloud_.size();
  std::vector<std::size_t> gone;
  std::size_t w = n0;
  for (std::size_t q = n0; q < solid_.id.size(); ++q) {
    const std::size_t k = q - n0;
    if (!keep[q]) {
      gone.push_back(pd_index_[k]);
      continue;
    }
    solid_.id[w] = solid_.id[q];
    solid_.body[w] = solid_.body[q];
    pd_index_[w - n0] = pd_index_[k];
    ++w;
  }
  solid_.id.resize(w);
  solid_.body.resize(w);
  pd_index_.resize(w - n0);
  retired_.insert(retired_.end(), gone.begin(), gone.end());
  refresh();
  return gone;
}

void Scene::retire_local(const std::vector<std::size_t>& pd_local) {
  std::vector<char> keep(solid_.size(), 1);
  for (std::size_t k = 0; k < pd_index_.size(); ++k)
    if (std::find(pd_local.begin(), pd_local.end(), pd_index_[k]) != pd_local.end()) keep[cloud_.size() + k] = 0;
  retire(keep);
}

bool Scene::is_free(std::size_t k) const {
  return k >= cloud_.size() && !pd_->local().is_prescribed(pd_index_[k - cloud_.size()]);
}

const double* Scene::reference_position(std::size_t k) const {
  if (k < cloud_.size()) return &cloud_.x0[3 * k];
  return pd_->local().reference_positions() + 3 * pd_index_[k - cloud_.size()];
}

}  // namespace tfsi::engine
