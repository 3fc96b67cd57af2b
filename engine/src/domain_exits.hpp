// Bodies that leave the fluid domain through an opening (the embolized clot through the outlet): which particles
// left, when, where and through which patch, and what fragments they formed. A particle that leaves in another
// way (through a wall) is no exit but a failure (guards.hpp).
#pragma once

#include "fluid_link.hpp"
#include "scene.hpp"
#include "tfsi/config/run_config.hpp"

#include <mpi.h>

#include <cstdint>
#include <string>
#include <vector>

namespace tfsi::engine {

// The open patches' faces and which of them count as exits (run.exit_patches; all open ones by default).
class ExitBoundary {
 public:
  ExitBoundary() = default;
  // Aborts the job (code 2) when run.exit_patches names a patch the mesh does not have or a wall.
  ExitBoundary(const FluidBoundary& b, const config::RunConfig& cfg);

  // The exit patch a point outside the fluid has left through: the nearest exit face (by distance to its centre)
  // that the point lies beyond ((x - c) . n > -tol) and within the face's radius + tol of its centre
  // sideways; -1 when none (the point left through a wall).
  int patch_left_through(const double* x, double tol) const { return patch_beyond(x, -tol, tol); }
  // The exit patch whose plane a point has crossed: the nearest exit face with (x - c) . n > along and x within the
  // face's radius + lateral of its centre sideways; -1 when none.
  int patch_beyond(const double* x, double along, double lateral) const;
  const std::string& patch_name(int p) const { return names_[static_cast<std::size_t>(p)]; }
  std::size_t exit_faces() const { return radius_.size(); }
  std::string exit_patch_list() const;

 private:
  std::vector<std::string> names_;
  std::vector<int> face_patch_;
  std::vector<double> centre_, normal_, radius_;
};

// Lattice points beyond an opening of the mesh (past the plane of one of its faces, within the face's radius +
// reach sideways): for anchors of walls made of mesh patches, which would otherwise wrap round the openings' rims.
bool beyond_an_opening(const FluidBoundary& b, const double* x, double reach);

// One particle that left the domain.
struct ExitRecord {
  std::int64_t id = 0;
  int body = 0;
  double time = 0;
  double x[3] = {0, 0, 0}, v[3] = {0, 0, 0};
  int patch = -1;
  double volume = 0;
};

// A connected piece of a body at the end of the run (bonds with a factor > 0), and whether it left.
struct Fragment {
  int body = 0;
  long particles = 0;
  double volume = 0;
  long left = 0;             // of its particles, how many left the domain
  double last_exit_time = -1;
};

// The intact-bond pieces of the deformable bodies (collective; the list on rank 0, empty elsewhere), largest
// first per body. exits: every rank's exit records (all ranks' on rank 0 suffice).
std::vector<Fragment> fragments(const Scene& scene, const std::vector<ExitRecord>& all_exits, MPI_Comm app);

// The summary's "exits" and "fragments" entries (JSON members, no surrounding braces): per deformable body its
// free particles, how many left, their volume, the first exit time, when the last one left (null while some
// remain) and the patches they took; then every fragment.
std::string exits_json(const std::vector<ExitRecord>& all_exits, const std::vector<Fragment>& fragments,
                       const config::RunConfig& cfg, const std::vector<long>& free_particles,
                       const ExitBoundary& boundary);

// Every rank's records on rank 0, ordered by time then id (collective).
std::vector<ExitRecord> gather_exits(const std::vector<ExitRecord>& mine, MPI_Comm app);

}  // namespace tfsi::engine
