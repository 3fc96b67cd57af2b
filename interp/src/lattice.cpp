#include "tfsi/interp/lattice.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace tfsi::interp {

CellStats cell_stats(const CellsView& cells) {
  CellStats s;
  s.lo.fill(std::numeric_limits<double>::infinity());
  s.hi.fill(-std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < cells.n; ++i) {
    for (int a = 0; a < 3; ++a) {
      s.lo[a] = std::min(s.lo[a], cells.bbox_min[3 * i + a]);
      s.hi[a] = std::max(s.hi[a], cells.bbox_max[3 * i + a]);
    }
    s.sum_cbrt_volume += std::cbrt(cells.volume[i]);
    s.sum_volume += cells.volume[i];
  }
  s.n = cells.n;
  return s;
}

double mean_cell_size(const CellStats& stats) {
  return stats.n ? stats.sum_cbrt_volume / double(stats.n) : 0.0;  // (55)
}

Lattice make_lattice(const std::array<double, 3>& lo, const std::array<double, 3>& hi, double spacing, bool fit,
                     double mean_size) {
  if (spacing <= 0.0) spacing = mean_size;
  if (!(spacing > 0.0))
    throw std::invalid_argument("make_lattice: give a pMesh spacing > 0, or cells with volume > 0 for heuristic (55)");
  Lattice l;
  for (int a = 0; a < 3; ++a) {
    const double len = hi[a] - lo[a];
    if (!(len > 0.0)) throw std::invalid_argument("make_lattice: empty extent on axis " + std::to_string(a));
    const double cells = len / spacing;
    if (cells > double(std::numeric_limits<index_t>::max() / 4))
      throw std::invalid_argument("make_lattice: spacing too small for the domain extent");
    index_t n = fit ? index_t(std::llround(cells)) : index_t(std::ceil(cells - 1e-9));
    n = std::max<index_t>(n, 1);
    l.n[a] = n;
    l.h[a] = fit ? len / double(n) : spacing;
    l.origin[a] = lo[a];
  }
  return l;
}

Lattice make_lattice(const CellsView& cells, double spacing, bool fit) {
  const CellStats s = cell_stats(cells);
  return make_lattice(s.lo, s.hi, spacing, fit, mean_cell_size(s));
}

}  // namespace tfsi::interp
