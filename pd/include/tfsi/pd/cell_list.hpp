#pragma once
// Uniform cell list over points (cell size h >= search radius): the PD model's neighbour search for the
// families (1) and for the anchors near a particle in the collision (50). Points outside the bounding box
// of the build points fall into the border cells.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace tfsi::pd {

struct CellList {
  double lo[3] = {0, 0, 0}, h = 1.0;  // empty until build(): visit() finds nothing
  long nc[3] = {0, 0, 0};
  std::vector<std::size_t> start;
  std::vector<std::int32_t> idx;
  long cell_of(double p, int k) const {
    long c = static_cast<long>(std::floor((p - lo[k]) / h));
    return std::clamp(c, 0L, nc[k] - 1);
  }
  void build(const double* p, std::size_t n, double hh) {
    h = hh;
    double hi[3];
    for (int k = 0; k < 3; ++k) {
      lo[k] = 1e300;
      hi[k] = -1e300;
    }
    for (std::size_t i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], p[3 * i + k]);
        hi[k] = std::max(hi[k], p[3 * i + k]);
      }
    if (n == 0)
      for (int k = 0; k < 3; ++k) lo[k] = hi[k] = 0.0;
    for (int k = 0; k < 3; ++k) nc[k] = std::max(1L, static_cast<long>(std::floor((hi[k] - lo[k]) / h)) + 1);
    const std::size_t ncell = static_cast<std::size_t>(nc[0] * nc[1] * nc[2]);
    start.assign(ncell + 1, 0);
    std::vector<std::size_t> cid(n);
    for (std::size_t i = 0; i < n; ++i) {
      cid[i] = static_cast<std::size_t>((cell_of(p[3 * i], 0) * nc[1] + cell_of(p[3 * i + 1], 1)) * nc[2] +
                                        cell_of(p[3 * i + 2], 2));
      ++start[cid[i] + 1];
    }
    for (std::size_t c = 0; c < ncell; ++c) start[c + 1] += start[c];
    idx.resize(n);
    std::vector<std::size_t> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) idx[fill[cid[i]]++] = static_cast<std::int32_t>(i);
  }
  // Calls fn(j) for every point in the cells overlapping the box [q - r, q + r].
  template <class Fn>
  void visit(const double q[3], double r, Fn&& fn) const {
    long c0[3], c1[3];
    for (int k = 0; k < 3; ++k) {
      c0[k] = static_cast<long>(std::floor((q[k] - r - lo[k]) / h));
      c1[k] = static_cast<long>(std::floor((q[k] + r - lo[k]) / h));
      c0[k] = std::max(c0[k], 0L);
      c1[k] = std::min(c1[k], nc[k] - 1);
      if (c0[k] > c1[k]) return;
    }
    for (long a = c0[0]; a <= c1[0]; ++a)
      for (long b = c0[1]; b <= c1[1]; ++b)
        for (long c = c0[2]; c <= c1[2]; ++c) {
          const std::size_t cell = static_cast<std::size_t>((a * nc[1] + b) * nc[2] + c);
          for (std::size_t s = start[cell]; s < start[cell + 1]; ++s) fn(static_cast<std::size_t>(idx[s]));
        }
  }
};

}  // namespace tfsi::pd
