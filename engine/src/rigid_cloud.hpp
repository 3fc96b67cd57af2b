// Particle clouds of static and prescribed-motion bodies, and their transfer to CFD cells.
//
// Particles sit on the global lattice (i + 1/2) d_p (aligned with the pMesh) inside each body's shape and
// carry the body's velocity law. They solve no PD: their positions advance with the prescribed velocity.
// Their transfer to a CFD cell uses the bounding-box weights of (38) with each particle a cuboid of edge d_p
// (Omega = 1 in (40) gives the volume fraction), summed directly over particles.
#pragma once

#include "tfsi/config/run_config.hpp"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace tfsi::engine {

// Structure of arrays; 3-vectors interleaved (x0 y0 z0 x1 ...).
struct RigidCloud {
  double spacing = 0;               // d_p
  std::vector<std::int64_t> id;     // global, deterministic (generation order)
  std::vector<int> body;            // index into the config's bodies
  std::vector<double> x0;           // reference positions
  std::vector<double> x;            // current positions
  std::vector<double> v;            // current velocities
  std::size_t size() const { return id.size(); }
};

// All lattice particles of all static/prescribed bodies (global; every rank builds the same cloud).
RigidCloud make_rigid_cloud(const std::vector<config::BodySpec>& bodies, double spacing);

// The part of `global` owned by `rank` of `n_ranks`: equal counts of the x-ordered particles (slabs).
RigidCloud partition_slabs(const RigidCloud& global, int rank, int n_ranks);

// Sets v = v_body(t) and advances x by the exact integral of the velocity law from t to t + dt.
void advance_prescribed(RigidCloud& cloud, const std::vector<config::BodySpec>& bodies, double t, double dt);
// v = v_body(t) without moving.
void set_prescribed_velocity(RigidCloud& cloud, const std::vector<config::BodySpec>& bodies, double t);

// Axis-aligned box (bounding box of the particle cuboids, grown by `margin`); valid == false if no particles.
struct Box {
  bool valid = false;
  double min[3] = {0, 0, 0};
  double max[3] = {0, 0, 0};
  bool contains(const Box& inner) const;
};
Box particle_box(const RigidCloud& cloud, double margin);
// One such box per body (index = body id, n_bodies entries; invalid where this cloud holds none of it).
std::vector<Box> body_boxes(const RigidCloud& cloud, double margin, std::size_t n_bodies);
// The same for n particles of edge `spacing` at x (3 per particle) belonging to body[p].
std::vector<Box> body_boxes(const double* x, const int* body, std::size_t n, double spacing, double margin,
                            std::size_t n_bodies);

// For each of n cells with bounding box [bb_min, bb_max] (3 doubles each, interleaved):
//   alpha_v[i]       = sum_p V(BB(C_i) ∩ cuboid_p)           (numerator of (37) with (38), (40), Omega = 1)
//   alpha_u_v[3i+k]  = sum_p v_p,k V(BB(C_i) ∩ cuboid_p)
// Uses a uniform bin grid of edge d_p over the particles: cost O(cells x bins touched + overlaps).
void particle_cell_overlap(const RigidCloud& cloud, std::size_t n_cells, const double* bb_min,
                           const double* bb_max, double* alpha_v, double* alpha_u_v);

}  // namespace tfsi::engine
