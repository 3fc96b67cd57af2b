// The rigid-body part of a velocity-increment field over the particles of one body (equal particle volumes):
// the translation and rotation with the same linear and angular momentum change. The reaction force uses it
// for the inertia of the fluid inside a body (Kempe & Froehlich 2012: rho_f d/dt int_body u dV and
// rho_f d/dt int_body r x u dV, the force and torque on the body as a whole), so that the deformation modes
// of the body are not fed back through it (docs/architecture.md, Forcing).
#pragma once

#include <array>

namespace tfsi::engine {

// Additive sums over particles (add two of them, or MPI_SUM their 16 doubles, to merge particle sets).
struct RigidMoments {
  double n = 0;                          // particle count
  std::array<double, 3> sx{};            // sum x
  std::array<double, 3> sdv{};           // sum dv
  std::array<double, 3> sx_dv{};         // sum x cross dv
  std::array<double, 6> sxx{};           // sum x x^T: xx, xy, xz, yy, yz, zz
  void add(const double* x, const double* dv);
  static constexpr int size = 16;        // doubles, in the order above (data())
  double* data() { return &n; }
};
static_assert(sizeof(RigidMoments) == RigidMoments::size * sizeof(double), "RigidMoments is 16 packed doubles");

struct RigidIncrement {
  std::array<double, 3> centre{}, dv{}, dw{};  // dv at the centre of the particles, dw: angular increment
  // dv + dw x (x - centre)
  std::array<double, 3> at(const double* x) const;
};

// The least-squares rigid increment of the summed field: equal sum of dv and of (x - c) x dv. A body without
// rotational inertia about some axis (one particle, a line of particles) gets no rotation about it.
RigidIncrement rigid_fit(const RigidMoments& m);

}  // namespace tfsi::engine
