#pragma once
// Synthetic Cartesian CFD cells for the interp tests: a uniform grid of the box [lo, hi], with the
// cells inside an optional box split 2x2x2 (a refined Cartesian mesh with hanging faces).

#include <array>
#include <vector>

#include "tfsi/interp/lattice.hpp"

namespace tfsi::interp::testing {

struct Cells {
  std::vector<double> centre, volume, bmin, bmax;
  CellsView view() const { return CellsView{volume.size(), centre.data(), volume.data(), bmin.data(), bmax.data(), nullptr}; }
  void add(const std::array<double, 3>& a, const std::array<double, 3>& b) {
    double v = 1.0;
    for (int d = 0; d < 3; ++d) {
      bmin.push_back(a[d]);
      bmax.push_back(b[d]);
      centre.push_back(0.5 * (a[d] + b[d]));
      v *= b[d] - a[d];
    }
    volume.push_back(v);
  }
};

inline Cells cartesian(const std::array<double, 3>& lo, const std::array<double, 3>& hi, const std::array<int, 3>& n,
                       const std::array<double, 3>& refine_lo = {1e9, 1e9, 1e9},
                       const std::array<double, 3>& refine_hi = {-1e9, -1e9, -1e9}) {
  Cells c;
  std::array<double, 3> h;
  for (int d = 0; d < 3; ++d) h[d] = (hi[d] - lo[d]) / n[d];
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) {
        const std::array<double, 3> a{lo[0] + i * h[0], lo[1] + j * h[1], lo[2] + k * h[2]};
        const std::array<double, 3> b{lo[0] + (i + 1) * h[0], lo[1] + (j + 1) * h[1], lo[2] + (k + 1) * h[2]};
        bool refine = true;
        for (int d = 0; d < 3; ++d) refine = refine && a[d] >= refine_lo[d] && b[d] <= refine_hi[d];
        if (!refine) {
          c.add(a, b);
          continue;
        }
        for (int s = 0; s < 8; ++s) {
          std::array<double, 3> sa, sb;
          for (int d = 0; d < 3; ++d) {
            const int bit = (s >> d) & 1;
            const double m = 0.5 * (a[d] + b[d]);
            sa[d] = bit ? m : a[d];
            sb[d] = bit ? b[d] : m;
          }
          c.add(sa, sb);
        }
      }
  return c;
}

}  // namespace tfsi::interp::testing
