#include "tfsi/geometry/nearest.hpp"

#include <CGAL/Orthogonal_k_neighbor_search.h>
#include <CGAL/Search_traits_3.h>
#include <CGAL/Simple_cartesian.h>

#include <cmath>
#include <limits>

namespace tfsi::geometry {

std::vector<double> nearest_distances(const double* from, std::size_t n, const double* to, std::size_t m) {
  using Kernel = CGAL::Simple_cartesian<double>;
  using Traits = CGAL::Search_traits_3<Kernel>;
  using Search = CGAL::Orthogonal_k_neighbor_search<Traits>;
  std::vector<double> out(n, std::numeric_limits<double>::infinity());
  if (m == 0) return out;
  std::vector<Kernel::Point_3> pts;
  pts.reserve(m);
  for (std::size_t j = 0; j < m; ++j) pts.emplace_back(to[3 * j], to[3 * j + 1], to[3 * j + 2]);
  Search::Tree tree(pts.begin(), pts.end());
  tree.build();
  for (std::size_t i = 0; i < n; ++i) {
    const Search search(tree, Kernel::Point_3(from[3 * i], from[3 * i + 1], from[3 * i + 2]), 1);
    out[i] = std::sqrt(search.begin()->second);  // squared distance
  }
  return out;
}

}  // namespace tfsi::geometry
