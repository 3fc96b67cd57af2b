// Wall anchors (paper Section 3.6, Fig. 10(a)): static particles on the particle lattice just outside the
// fluid domain, which deformable bodies adhere to (46)-(49) and collide with (50).
#pragma once

#include "tfsi/config/run_config.hpp"

#include <vector>

namespace tfsi::engine {

// Lattice points (i + 1/2) d_p (the particles' and pMesh's lattice) outside wall.fluid_region, inside
// wall.region when given, and within wall.thickness of a lattice point inside fluid_region: the anchor
// layer hugging the fluid side of the wall. Interleaved x0 y0 z0 x1 ...; deterministic order. For a wall with a
// fluid_region (walls made of mesh patches take their anchors from the faces: Scene::anchors_of).
std::vector<double> make_wall_anchors(const config::WallSpec& wall, double spacing);

}  // namespace tfsi::engine
