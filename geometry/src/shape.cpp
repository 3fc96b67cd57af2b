#include "tfsi/geometry/shape.hpp"

#include "tfsi/geometry/surface.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

namespace tfsi::geometry {

struct Shape::Node {
  enum Kind { Box, Cylinder, Sphere, Surface, Union, Intersection, Difference } kind;
  Vec3 a{}, b{};  // box: min, max; cylinder: base, axis; sphere: centre
  double r = 0.0;
  std::shared_ptr<const geometry::Surface> surface;
  std::shared_ptr<const Node> l, rgt;
};

namespace {
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }

bool inside(const Shape::Node& n, const Vec3& p) {
  switch (n.kind) {
    case Shape::Node::Box:
      for (int i = 0; i < 3; ++i)
        if (p[i] < n.a[i] || p[i] > n.b[i]) return false;
      return true;
    case Shape::Node::Cylinder: {
      // Axial coordinate t in [0, 1] along the axis, radial distance <= radius.
      const Vec3 d = sub(p, n.a);
      const double aa = dot(n.b, n.b);
      const double t = dot(d, n.b) / aa;
      if (t < 0.0 || t > 1.0) return false;
      return dot(d, d) - t * t * aa <= n.r * n.r;
    }
    case Shape::Node::Sphere: {
      const Vec3 d = sub(p, n.a);
      return dot(d, d) <= n.r * n.r;
    }
    case Shape::Node::Surface: return n.surface->contains(p);
    case Shape::Node::Union: return inside(*n.l, p) || inside(*n.rgt, p);
    case Shape::Node::Intersection: return inside(*n.l, p) && inside(*n.rgt, p);
    case Shape::Node::Difference: return inside(*n.l, p) && !inside(*n.rgt, p);
  }
  return false;
}

void inside(const Shape::Node& n, const double* xyz, std::size_t count, std::uint8_t* out) {
  switch (n.kind) {
    case Shape::Node::Surface: n.surface->contains(xyz, count, out); return;
    case Shape::Node::Union:
    case Shape::Node::Intersection:
    case Shape::Node::Difference: {
      inside(*n.l, xyz, count, out);
      std::vector<std::uint8_t> right(count);
      inside(*n.rgt, xyz, count, right.data());
      for (std::size_t i = 0; i < count; ++i)
        out[i] = n.kind == Shape::Node::Union          ? (out[i] || right[i])
                 : n.kind == Shape::Node::Intersection ? (out[i] && right[i])
                                                       : (out[i] && !right[i]);
      return;
    }
    default:
      for (std::size_t i = 0; i < count; ++i) out[i] = inside(n, {xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]});
  }
}

Aabb bbox(const Shape::Node& n) {
  Aabb b;
  switch (n.kind) {
    case Shape::Node::Box: b.min = n.a; b.max = n.b; return b;
    case Shape::Node::Cylinder: {
      // The end-cap discs have half-extent r * sqrt(1 - (a_i/|a|)^2) along axis i.
      const double aa = dot(n.b, n.b);
      for (int i = 0; i < 3; ++i) {
        const double e = n.r * std::sqrt(std::max(0.0, 1.0 - n.b[i] * n.b[i] / aa));
        const double end = n.a[i] + n.b[i];
        b.min[i] = std::min(n.a[i], end) - e;
        b.max[i] = std::max(n.a[i], end) + e;
      }
      return b;
    }
    case Shape::Node::Sphere:
      for (int i = 0; i < 3; ++i) {
        b.min[i] = n.a[i] - n.r;
        b.max[i] = n.a[i] + n.r;
      }
      return b;
    case Shape::Node::Surface: return n.surface->bounding_box();
    case Shape::Node::Union:
    case Shape::Node::Intersection: {
      const Aabb l = bbox(*n.l), r = bbox(*n.rgt);
      if (n.kind == Shape::Node::Union && l.empty()) return r;  // an empty part adds nothing to the hull
      if (n.kind == Shape::Node::Union && r.empty()) return l;
      for (int i = 0; i < 3; ++i) {
        b.min[i] = n.kind == Shape::Node::Union ? std::min(l.min[i], r.min[i]) : std::max(l.min[i], r.min[i]);
        b.max[i] = n.kind == Shape::Node::Union ? std::max(l.max[i], r.max[i]) : std::min(l.max[i], r.max[i]);
      }
      return b;
    }
    case Shape::Node::Difference: return bbox(*n.l);
  }
  return b;
}

std::shared_ptr<Shape::Node> node(Shape::Node::Kind k) {
  auto n = std::make_shared<Shape::Node>();
  n->kind = k;
  return n;
}
}  // namespace

Shape Shape::box(const Vec3& lo, const Vec3& hi) {
  auto n = node(Node::Box);
  n->a = lo;
  n->b = hi;
  return Shape(n);
}
Shape Shape::cylinder_along(const Vec3& base, const Vec3& axis, double radius) {
  if (!(radius > 0.0)) throw std::invalid_argument("Shape::cylinder: radius must be > 0");
  if (!(dot(axis, axis) > 0.0)) throw std::invalid_argument("Shape::cylinder: the axis must be nonzero");
  auto n = node(Node::Cylinder);
  n->a = base;
  n->b = axis;
  n->r = radius;
  return Shape(n);
}
Shape Shape::cylinder(const Vec3& a, const Vec3& b, double radius) { return cylinder_along(a, sub(b, a), radius); }
Shape Shape::sphere(const Vec3& c, double radius) {
  if (!(radius > 0.0)) throw std::invalid_argument("Shape::sphere: radius must be > 0");
  auto n = node(Node::Sphere);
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
Shape Shape::surface(std::shared_ptr<const Surface> s) {
  if (!s) throw std::invalid_argument("Shape::surface: no surface");
  auto n = node(Node::Surface);
  n->surface = std::move(s);
  return Shape(n);
}
Shape Shape::operator|(const Shape& o) const {
  auto n = node(Node::Union);
  n->l = node_;
  n->rgt = o.node_;
  return Shape(n);
}
Shape Shape::operator&(const Shape& o) const {
  auto n = node(Node::Intersection);
  n->l = node_;
  n->rgt = o.node_;
  return Shape(n);
}
Shape Shape::operator-(const Shape& o) const {
  auto n = node(Node::Difference);
  n->l = node_;
  n->rgt = o.node_;
  return Shape(n);
}
bool Shape::contains(const Vec3& p) const { return inside(*node_, p); }
void Shape::contains(const double* xyz, std::size_t n, std::uint8_t* out) const { inside(*node_, xyz, n, out); }
Aabb Shape::bounding_box() const { return bbox(*node_); }
void Shape::bounds(Vec3& lo, Vec3& hi) const {
  const Aabb b = bbox(*node_);
  lo = b.min;
  hi = b.max;
}

}  // namespace tfsi::geometry
