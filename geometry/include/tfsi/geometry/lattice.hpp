#pragma once
// The particle lattice: points origin + (i + 1/2, j + 1/2, k + 1/2) d (cell centres of a grid of spacing d
// anchored at origin, e.g. the pMesh). The one generator of particle sets for tests and production.
#include "tfsi/geometry/shape.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace tfsi::geometry {

// A block of lattice points: indices first[k] .. first[k] + count[k] - 1 along each axis.
struct LatticeBlock {
  double spacing = 0;
  Vec3 origin{};
  std::array<long, 3> first{};
  std::array<long, 3> count{};
  std::size_t size() const { return static_cast<std::size_t>(count[0] * count[1] * count[2]); }
  // Flat index of local (i, j, k), i slowest.
  std::size_t at(long i, long j, long k) const { return static_cast<std::size_t>((i * count[1] + j) * count[2] + k); }
  Vec3 point(long i, long j, long k) const {
    return {origin[0] + (first[0] + i + 0.5) * spacing, origin[1] + (first[1] + j + 0.5) * spacing,
            origin[2] + (first[2] + k + 0.5) * spacing};
  }
};

// A block holding every lattice point of the box and at least one layer beyond it on each side (a margin that
// keeps rounding out).
LatticeBlock covering_block(const Aabb& box, double spacing, const Vec3& origin = {0.0, 0.0, 0.0});

// inside[at(i, j, k)] = 1 where the shape holds the block's point (i, j, k): evaluated plane by plane in batches.
std::vector<std::uint8_t> inside_flags(const Shape& shape, const LatticeBlock& block);

// Does the shape hold any lattice point? (Stops at the first.)
bool holds_lattice_point(const Shape& shape, double spacing, const Vec3& origin = {0.0, 0.0, 0.0});

enum class LatticeOrder {
  Lexicographic,  // i slowest, then j, then k (the engine's particle ids)
  Morton,         // Z-curve of the lattice indices: bond families touch compact ranges of memory
};

// The lattice points inside the shape, interleaved x0 y0 z0 x1 ...
std::vector<double> lattice_points(const Shape& shape, double spacing, const Vec3& origin = {0.0, 0.0, 0.0},
                                   LatticeOrder order = LatticeOrder::Morton);

}  // namespace tfsi::geometry
