#pragma once
// Direct binning of an interval onto one lattice axis: the voxel index range it covers and the
// 1-D overlap lengths. A box's overlap with voxel (i,j,k) is the product of the three. (38), (39)

#include <algorithm>
#include <cmath>
#include <vector>

#include "tfsi/interp/lattice.hpp"

namespace tfsi::interp::detail {

/// Overlaps of [lo, hi] with voxels [o + i h, o + (i+1) h), i in [clip0, clip1).
/// Writes overlaps of voxels first .. first+count-1 into buf; end voxels whose overlap is below
/// 1e-12 h (round-off contact) are trimmed. Returns count (0: no overlap).
inline index_t bin_axis(double lo, double hi, double o, double h, index_t clip0, index_t clip1,
                        std::vector<double>& buf, index_t& first) {
  const double tol = 1e-12 * h;
  const double a = std::floor((lo - o) / h), b = std::ceil((hi - o) / h);
  index_t i0 = a < double(clip0) ? clip0 : (a > double(clip1) ? clip1 : index_t(a));
  index_t i1 = b > double(clip1) ? clip1 : (b < double(clip0) ? clip0 : index_t(b));
  auto ov = [&](index_t i) { return std::min(hi, o + (i + 1) * h) - std::max(lo, o + i * h); };
  while (i0 < i1 && ov(i0) <= tol) ++i0;
  while (i1 > i0 && ov(i1 - 1) <= tol) --i1;
  if (i1 <= i0) return 0;
  const index_t m = i1 - i0;
  if (buf.size() < std::size_t(m)) buf.resize(std::size_t(m));
  for (index_t i = i0; i < i1; ++i) buf[std::size_t(i - i0)] = ov(i);
  first = i0;
  return m;
}

}  // namespace tfsi::interp::detail
