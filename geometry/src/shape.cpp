#include "tfsi/geometry/shape.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <stdexcept>

namespace tfsi::geometry {

struct Shape::Node {
  enum Kind { Box, Cylinder, Sphere, Union, Intersection, Difference } kind;
  Vec3 a{}, b{};
  double r = 0.0;
  std::shared_ptr<const Node> l, rgt;
};

namespace {
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }

bool inside(const Shape::Node& n, const Vec3& p) {
  switch (n.kind) {
    case Shape::Node::Box:
      return p[0] >= n.a[0] && p[0] <= n.b[0] && p[1] >= n.a[1] && p[1] <= n.b[1] && p[2] >= n.a[2] &&
             p[2] <= n.b[2];
    case Shape::Node::Cylinder: {
      const Vec3 ax = sub(n.b, n.a), d = sub(p, n.a);
      const double L2 = dot(ax, ax), t = dot(d, ax);
      if (t < 0.0 || t > L2) return false;
      return dot(d, d) - t * t / L2 <= n.r * n.r;
    }
    case Shape::Node::Sphere: {
      const Vec3 d = sub(p, n.a);
      return dot(d, d) <= n.r * n.r;
    }
    case Shape::Node::Union: return inside(*n.l, p) || inside(*n.rgt, p);
    case Shape::Node::Intersection: return inside(*n.l, p) && inside(*n.rgt, p);
    case Shape::Node::Difference: return inside(*n.l, p) && !inside(*n.rgt, p);
  }
  return false;
}

void bbox(const Shape::Node& n, Vec3& lo, Vec3& hi) {
  switch (n.kind) {
    case Shape::Node::Box: lo = n.a; hi = n.b; return;
    case Shape::Node::Cylinder:
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(n.a[k], n.b[k]) - n.r;
        hi[k] = std::max(n.a[k], n.b[k]) + n.r;
      }
      return;
    case Shape::Node::Sphere:
      for (int k = 0; k < 3; ++k) {
        lo[k] = n.a[k] - n.r;
        hi[k] = n.a[k] + n.r;
      }
      return;
    case Shape::Node::Union:
    case Shape::Node::Intersection: {
      Vec3 l1, h1, l2, h2;
      bbox(*n.l, l1, h1);
      bbox(*n.rgt, l2, h2);
      for (int k = 0; k < 3; ++k) {
        lo[k] = n.kind == Shape::Node::Union ? std::min(l1[k], l2[k]) : std::max(l1[k], l2[k]);
        hi[k] = n.kind == Shape::Node::Union ? std::max(h1[k], h2[k]) : std::min(h1[k], h2[k]);
      }
      return;
    }
    case Shape::Node::Difference: bbox(*n.l, lo, hi); return;
  }
}
}  // namespace

Shape Shape::box(const Vec3& lo, const Vec3& hi) {
  auto n = std::make_shared<Node>();
  n->kind = Node::Box;
  n->a = lo;
  n->b = hi;
  return Shape(n);
}
Shape Shape::cylinder(const Vec3& a, const Vec3& b, double radius) {
  if (!(radius > 0.0)) throw std::invalid_argument("Shape::cylinder: radius must be > 0");
  auto n = std::make_shared<Node>();
  n->kind = Node::Cylinder;
  n->a = a;
  n->b = b;
  n->r = radius;
  return Shape(n);
}
Shape Shape::sphere(const Vec3& c, double radius) {
  if (!(radius > 0.0)) throw std::invalid_argument("Shape::sphere: radius must be > 0");
  auto n = std::make_shared<Node>();
  n->kind = Node::Sphere;
  n->a = c;
  n->r = radius;
  return Shape(n);
}
Shape Shape::orthogonal_cylinders(const Vec3& c, const Vec3& e1, const Vec3& e2, double radius, double len) {
  auto axis = [&](const Vec3& e) {
    const double ne = std::sqrt(dot(e, e));
    const Vec3 h{0.5 * len * e[0] / ne, 0.5 * len * e[1] / ne, 0.5 * len * e[2] / ne};
    return cylinder({c[0] - h[0], c[1] - h[1], c[2] - h[2]}, {c[0] + h[0], c[1] + h[1], c[2] + h[2]}, radius);
  };
  return axis(e1) & axis(e2);
}
Shape Shape::operator|(const Shape& o) const {
  auto n = std::make_shared<Node>();
  n->kind = Node::Union;
  n->l = node_;
  n->rgt = o.node_;
  return Shape(n);
}
Shape Shape::operator&(const Shape& o) const {
  auto n = std::make_shared<Node>();
  n->kind = Node::Intersection;
  n->l = node_;
  n->rgt = o.node_;
  return Shape(n);
}
Shape Shape::operator-(const Shape& o) const {
  auto n = std::make_shared<Node>();
  n->kind = Node::Difference;
  n->l = node_;
  n->rgt = o.node_;
  return Shape(n);
}
bool Shape::contains(const Vec3& p) const { return inside(*node_, p); }
void Shape::bounds(Vec3& lo, Vec3& hi) const { bbox(*node_, lo, hi); }

std::vector<double> lattice_points(const Shape& shape, double dp, const Vec3& origin) {
  if (!(dp > 0.0)) throw std::invalid_argument("lattice_points: dp must be > 0");
  Vec3 lo, hi;
  shape.bounds(lo, hi);
  long i0[3], i1[3];
  for (int k = 0; k < 3; ++k) {
    i0[k] = static_cast<long>(std::floor((lo[k] - origin[k]) / dp)) - 1;
    i1[k] = static_cast<long>(std::ceil((hi[k] - origin[k]) / dp)) + 1;
  }
  // Points in Morton (Z-curve) order of their lattice indices: bond families then touch compact ranges of
  // memory, which keeps the per-step neighbour gathers in cache for large clouds.
  auto spread = [](std::uint64_t v) {
    v &= 0x1fffff;
    v = (v | v << 32) & 0x1f00000000ffffULL;
    v = (v | v << 16) & 0x1f0000ff0000ffULL;
    v = (v | v << 8) & 0x100f00f00f00f00fULL;
    v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
    v = (v | v << 2) & 0x1249249249249249ULL;
    return v;
  };
  std::vector<std::pair<std::uint64_t, std::array<double, 3>>> keyed;
  for (long i = i0[0]; i <= i1[0]; ++i)
    for (long j = i0[1]; j <= i1[1]; ++j)
      for (long k = i0[2]; k <= i1[2]; ++k) {
        const Vec3 p{origin[0] + (i + 0.5) * dp, origin[1] + (j + 0.5) * dp, origin[2] + (k + 0.5) * dp};
        if (!shape.contains(p)) continue;
        const std::uint64_t key = spread(static_cast<std::uint64_t>(i - i0[0])) |
                                  spread(static_cast<std::uint64_t>(j - i0[1])) << 1 |
                                  spread(static_cast<std::uint64_t>(k - i0[2])) << 2;
        keyed.push_back({key, p});
      }
  std::sort(keyed.begin(), keyed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<double> out;
  out.reserve(3 * keyed.size());
  for (const auto& kp : keyed) out.insert(out.end(), kp.second.begin(), kp.second.end());
  return out;
}

}  // namespace tfsi::geometry
