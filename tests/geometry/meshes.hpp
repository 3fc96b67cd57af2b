#pragma once
// Closed triangulated test surfaces (flat: 9 doubles per triangle, outward normals), vertices rounded to float so
// that binary STL (float32) and ASCII STL / OBJ hold the same numbers.
#include <cmath>
#include <vector>

namespace tfsi::geometry::test {

inline double f32(double x) { return static_cast<double>(static_cast<float>(x)); }

inline void add_triangle(std::vector<double>& t, const double* a, const double* b, const double* c) {
  for (const double* p : {a, b, c})
    for (int k = 0; k < 3; ++k) t.push_back(f32(p[k]));
}

// UV sphere of n_phi x n_theta quads (poles: fans). Chordal error (largest distance of the sphere from the
// triangles) below r (1 - cos(max(pi / n_theta, pi / n_phi))).
inline std::vector<double> sphere(const double c[3], double r, int n_phi, int n_theta) {
  std::vector<double> t;
  auto at = [&](int i, int j, double* p) {
    const double th = M_PI * j / n_theta, ph = 2 * M_PI * (i % n_phi) / n_phi;
    p[0] = c[0] + r * std::sin(th) * std::cos(ph);
    p[1] = c[1] + r * std::sin(th) * std::sin(ph);
    p[2] = c[2] + r * std::cos(th);
    if (j == 0 || j == n_theta) p[0] = c[0], p[1] = c[1];
  };
  for (int j = 0; j < n_theta; ++j)
    for (int i = 0; i < n_phi; ++i) {
      double a[3], b[3], d[3], e[3];
      at(i, j, a), at(i, j + 1, b), at(i + 1, j + 1, d), at(i + 1, j, e);
      if (j > 0) add_triangle(t, a, b, e);
      if (j < n_theta - 1) add_triangle(t, b, d, e);
    }
  return t;
}

// Closed cylinder from base along +z with length len: n sides (polygon inscribed in the circle).
inline std::vector<double> cylinder_z(const double base[3], double r, double len, int n) {
  std::vector<double> t;
  const double bot[3] = {base[0], base[1], base[2]}, top[3] = {base[0], base[1], base[2] + len};
  for (int i = 0; i < n; ++i) {
    const double a0 = 2 * M_PI * i / n, a1 = 2 * M_PI * ((i + 1) % n) / n;
    const double p0[3] = {base[0] + r * std::cos(a0), base[1] + r * std::sin(a0), base[2]};
    const double p1[3] = {base[0] + r * std::cos(a1), base[1] + r * std::sin(a1), base[2]};
    const double q0[3] = {p0[0], p0[1], top[2]}, q1[3] = {p1[0], p1[1], top[2]};
    add_triangle(t, bot, p1, p0);
    add_triangle(t, top, q0, q1);
    add_triangle(t, p0, p1, q1);
    add_triangle(t, p0, q1, q0);
  }
  return t;
}

// Axis-aligned box [lo, hi] as 12 triangles.
inline std::vector<double> box(const double lo[3], const double hi[3]) {
  std::vector<double> t;
  auto v = [&](int m, double* p) {
    for (int k = 0; k < 3; ++k) p[k] = (m >> k & 1) ? hi[k] : lo[k];
  };
  // Faces as corner masks, counter-clockwise seen from outside.
  const int f[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : f) {
    double a[3], b[3], c[3], d[3];
    v(q[0], a), v(q[1], b), v(q[2], c), v(q[3], d);
    add_triangle(t, a, b, c);
    add_triangle(t, a, c, d);
  }
  return t;
}

// The same triangles with their vertex order reversed (normals flipped).
inline std::vector<double> flipped(const std::vector<double>& t) {
  std::vector<double> o(t);
  for (std::size_t i = 0; i < o.size(); i += 9)
    for (int k = 0; k < 3; ++k) std::swap(o[i + 3 + k], o[i + 6 + k]);
  return o;
}

}  // namespace tfsi::geometry::test
