#pragma once
// Wall anchors from the CFD mesh's own wall faces: the lattice points beyond the wall, within a thickness of it.
#include "tfsi/geometry/shape.hpp"

#include <vector>

namespace tfsi::geometry {

// `wall`: the wall faces as triangles (flat, 9 doubles each; orientation free), together bounding the fluid
// but for its openings (inlets, outlets), which are closed by a triangulation of their rims to tell the fluid
// side. Returns the lattice points origin + (i + 1/2) d outside that closed fluid region whose distance to the
// wall triangles is at most `thickness` (signed distance in (0, thickness]; beyond the openings' patches no
// distance is measured to them, only to the wall), in lexicographic order of (i, j, k), interleaved.
// Throws SurfaceError when the faces cannot be closed into a volume.
std::vector<double> lattice_points_beyond_wall(const std::vector<double>& wall, double spacing, double thickness,
                                               const Vec3& origin = {0.0, 0.0, 0.0});

}  // namespace tfsi::geometry
