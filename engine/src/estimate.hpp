// Size and memory of a scene, estimated from the config alone, before anything is allocated (tfsi info,
// tfsi check, and the memory limit of tfsi run).
//
// Counts come from the particle lattice itself, walked by config::lattice_walk: exactly when a box holds at
// most EstimateOptions::scan_points lattice points, else on a stratified sample of them. Particles: lattice
// points inside each body (as make_rigid_cloud); bonds: the family members of each deformable particle
// that are deformable particles (as pd::Model); anchors and adhesive bonds: as make_wall_anchors and
// pd::Model::add_anchors; pMesh voxels: the lattice points of the bodies' active boxes (grown by
// coupling.active_margin and by half a fluid cell, the cells' overhang) inside the fluid: the mesh's
// bounding box when given (EstimateOptions::domain), and wholly inside the walls' fluid regions when there are walls.
#pragma once

#include "tfsi/config/run_config.hpp"

#include <optional>
#include <string>
#include <vector>

namespace tfsi::engine {

struct EstimateOptions {
  double scan_points = 4e6;    // lattice points walked per box for counts
  double family_points = 4e7;  // family-member tests for the bond counts (points x family size)
  double cell_size = 0;        // fluid cell edge near the bodies, m; 0: d_p (the heuristic (55))
  std::optional<config::Aabb> domain;  // bounding box of the fluid mesh; unset: the active boxes are all fluid
  int engine_ranks = 1;
};

struct BodyEstimate {
  std::string name;
  double particles = 0;
  bool exact = true;  // counted over the whole lattice of its bounding box
};

struct SceneEstimate {
  std::vector<BodyEstimate> bodies;
  double particles = 0, rigid_particles = 0, deformable_particles = 0;
  double bonds = 0;           // directed family bonds of the deformable particles (pd::Model::num_bonds)
  double anchors = 0;         // wall anchor particles (0 without a deformable body: walls are ignored)
  std::vector<std::string> patch_walls;  // walls given by mesh patches: their anchors are not in the estimate
  double adhesive_bonds = 0;  // deformable particle - anchor pairs closer than the horizon
  double anchor_scan_points = 0;  // lattice points make_wall_anchors flags while it builds the anchors
  double voxels = 0;          // pMesh voxels over the exchanged cells, all engine ranks together
  double cells = 0;           // exchanged fluid cells (of cell_size)
  double family_size = 0;     // members of a complete family
  bool exact = true;          // every count from a full lattice walk
};

SceneEstimate estimate_scene(const config::RunConfig& cfg, const EstimateOptions& opt = {});

// Peak memory of the engine, bytes: per rank (the largest, rank 0) and summed over the ranks.
struct MemoryEstimate {
  double per_rank = 0, total = 0;
  double replicated = 0;  // of per_rank: what every rank holds in full (the global clouds, the anchors)
};
MemoryEstimate estimate_memory(const SceneEstimate& scene, int engine_ranks);

// The config with particles.spacing replaced by d, and the keys derived from the spacing (active_margin,
// wall thickness) re-derived.
config::RunConfig with_spacing(const config::RunConfig& cfg, double d);

// The smallest particle spacing (within 2 %) whose estimated total memory is at most limit_bytes; 0 if
// none (the fixed part alone exceeds the limit).
double spacing_that_fits(const config::RunConfig& cfg, double limit_bytes, const EstimateOptions& opt = {});

}  // namespace tfsi::engine
