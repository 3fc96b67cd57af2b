#pragma once
// Distances from points to the nearest of a second set of points (a k-d tree: CGAL Spatial_searching).
#include <cstddef>
#include <vector>

namespace tfsi::geometry {

// For each of the n points `from` (x0 y0 z0 x1 ...), the distance to the nearest of the m points `to`;
// infinity when m == 0.
std::vector<double> nearest_distances(const double* from, std::size_t n, const double* to, std::size_t m);

}  // namespace tfsi::geometry
