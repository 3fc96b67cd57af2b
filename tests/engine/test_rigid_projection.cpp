// The rigid-body part of a velocity-increment field (engine/src/rigid_projection.hpp), used for the inertia
// of the fluid inside a body in the reaction force.
#include <catch2/catch.hpp>

#include "rigid_projection.hpp"

#include <array>
#include <cmath>
#include <vector>

using namespace tfsi::engine;

namespace {

// A 4 x 3 x 2 block of particles, off the origin, and a few stray ones: no symmetry to hide behind.
std::vector<double> cloud() {
  std::vector<double> x;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 2; ++k) x.insert(x.end(), {1.0 + 0.1 * i, -2.0 + 0.1 * j, 0.5 + 0.1 * k});
  x.insert(x.end(), {1.5, -1.9, 0.9, 0.8, -2.3, 0.4});
  return x;
}

std::array<double, 3> cross(const double* a, const double* b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

RigidMoments moments(const std::vector<double>& x, const std::vector<double>& dv) {
  RigidMoments m;
  for (std::size_t p = 0; p < x.size() / 3; ++p) m.add(&x[3 * p], &dv[3 * p]);
  return m;
}

}  // namespace

TEST_CASE("a rigid increment field is reproduced exactly", "[rigid_projection]") {
  const std::vector<double> x = cloud();
  const double a[3] = {0.3, -0.2, 0.05}, w[3] = {0.7, -1.1, 0.4}, o[3] = {1.2, -1.9, 0.6};
  std::vector<double> dv(x.size());
  for (std::size_t p = 0; p < x.size() / 3; ++p) {
    const double r[3] = {x[3 * p] - o[0], x[3 * p + 1] - o[1], x[3 * p + 2] - o[2]};
    const auto wr = cross(w, r);
    for (int k = 0; k < 3; ++k) dv[3 * p + k] = a[k] + wr[k];
  }
  const RigidIncrement r = rigid_fit(moments(x, dv));
  for (int k = 0; k < 3; ++k) CHECK(r.dw[k] == Approx(w[k]).epsilon(1e-9));
  for (std::size_t p = 0; p < x.size() / 3; ++p) {
    const auto d = r.at(&x[3 * p]);
    for (int k = 0; k < 3; ++k) CHECK(d[k] == Approx(dv[3 * p + k]).margin(1e-12));
  }
}

TEST_CASE("a stretch along the body's principal axes has no rigid part", "[rigid_projection]") {
  // dv = E (x - c) with E diagonal on the aligned block: zero sum, and zero angular momentum because E commutes
  // with the block's second moment S (a shear, or a stretch of an unaligned body, has sum r x E r != 0: it
  // does carry angular momentum, and its rigid part rightly rotates).
  std::vector<double> x = cloud();
  x.resize(x.size() - 6);  // the block alone
  RigidMoments m0;
  for (std::size_t p = 0; p < x.size() / 3; ++p) m0.add(&x[3 * p], &x[3 * p]);  // only for the centre
  const RigidIncrement c = rigid_fit(m0);
  const double E[3] = {0.5, -0.3, 0.1};
  std::vector<double> dv(x.size());
  for (std::size_t p = 0; p < x.size() / 3; ++p)
    for (int i = 0; i < 3; ++i) dv[3 * p + i] = E[i] * (x[3 * p + i] - c.centre[i]);
  const RigidIncrement r = rigid_fit(moments(x, dv));
  for (int k = 0; k < 3; ++k) {
    CHECK(std::fabs(r.dv[k]) < 1e-12);
    CHECK(std::fabs(r.dw[k]) < 1e-9);
  }
}

TEST_CASE("any field: the rigid part has the field's linear and angular momentum", "[rigid_projection]") {
  const std::vector<double> x = cloud();
  std::vector<double> dv(x.size());
  for (std::size_t i = 0; i < dv.size(); ++i) dv[i] = std::sin(1.7 * static_cast<double>(i) + 0.3) * (1 + 0.01 * i);
  const RigidIncrement r = rigid_fit(moments(x, dv));
  double P[3] = {0, 0, 0}, Pr[3] = {0, 0, 0}, L[3] = {0, 0, 0}, Lr[3] = {0, 0, 0};
  for (std::size_t p = 0; p < x.size() / 3; ++p) {
    const auto d = r.at(&x[3 * p]);
    const double rr[3] = {x[3 * p] - r.centre[0], x[3 * p + 1] - r.centre[1], x[3 * p + 2] - r.centre[2]};
    const auto l = cross(rr, &dv[3 * p]), lr = cross(rr, d.data());
    for (int k = 0; k < 3; ++k) {
      P[k] += dv[3 * p + k];
      Pr[k] += d[k];
      L[k] += l[k];
      Lr[k] += lr[k];
    }
  }
  for (int k = 0; k < 3; ++k) {
    CHECK(Pr[k] == Approx(P[k]).margin(1e-12));
    CHECK(Lr[k] == Approx(L[k]).margin(1e-10));
  }
}

TEST_CASE("moments add: two halves merged equal the whole (the MPI_SUM over engine ranks)", "[rigid_projection]") {
  const std::vector<double> x = cloud();
  std::vector<double> dv(x.size());
  for (std::size_t i = 0; i < dv.size(); ++i) dv[i] = std::cos(0.9 * static_cast<double>(i));
  const std::size_t half = 3 * (x.size() / 6);
  const RigidMoments whole = moments(x, dv);
  RigidMoments a = moments({x.begin(), x.begin() + half}, {dv.begin(), dv.begin() + half});
  const RigidMoments b = moments({x.begin() + half, x.end()}, {dv.begin() + half, dv.end()});
  for (int i = 0; i < RigidMoments::size; ++i) a.data()[i] += const_cast<RigidMoments&>(b).data()[i];
  const RigidIncrement r1 = rigid_fit(whole), r2 = rigid_fit(a);
  for (int k = 0; k < 3; ++k) {
    CHECK(r2.dv[k] == Approx(r1.dv[k]).margin(1e-13));
    CHECK(r2.dw[k] == Approx(r1.dw[k]).margin(1e-10));
  }
}

TEST_CASE("degenerate bodies: none, one particle, a line of particles", "[rigid_projection]") {
  const RigidIncrement none = rigid_fit(RigidMoments{});
  for (int k = 0; k < 3; ++k) CHECK(none.dv[k] == 0.0);
  const double x1[3] = {1, 2, 3}, dv1[3] = {0.1, -0.2, 0.3};
  RigidMoments one;
  one.add(x1, dv1);
  const RigidIncrement r1 = rigid_fit(one);
  const auto d1 = r1.at(x1);
  for (int k = 0; k < 3; ++k) {
    CHECK(d1[k] == Approx(dv1[k]));
    CHECK(r1.dw[k] == 0.0);
  }
  // A line along x spinning about z: dv = w e_z x r. The spin about the line itself is undetermined (zero
  // inertia); the fit must still give every particle its increment, finite.
  RigidMoments line;
  std::vector<double> xs, dvs;
  for (int i = 0; i < 5; ++i) {
    const double x[3] = {0.1 * i, 1.0, -1.0}, dv[3] = {0.0, 2.0 * (0.1 * i - 0.2), 0.0};
    line.add(x, dv);
    xs.insert(xs.end(), x, x + 3);
    dvs.insert(dvs.end(), dv, dv + 3);
  }
  const RigidIncrement rl = rigid_fit(line);
  CHECK(rl.dw[2] == Approx(2.0));
  for (int i = 0; i < 5; ++i) {
    const auto d = rl.at(&xs[3 * i]);
    for (int k = 0; k < 3; ++k) CHECK(d[k] == Approx(dvs[3 * i + k]).margin(1e-9));
  }
}
