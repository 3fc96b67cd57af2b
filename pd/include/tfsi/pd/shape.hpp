#pragma once
// The particle geometry lives in tfsi_geometry (shared with the engine's config): pd keeps its names.
#include "tfsi/geometry/lattice.hpp"
#include "tfsi/geometry/shape.hpp"

namespace tfsi::pd {

using geometry::lattice_points;
using geometry::Shape;
using geometry::Vec3;

}  // namespace tfsi::pd
