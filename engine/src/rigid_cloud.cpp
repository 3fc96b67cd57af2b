#include "rigid_cloud.hpp"

#include "tfsi/geometry/lattice.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace tfsi::engine {

RigidCloud make_rigid_cloud(const std::vector<config::BodySpec>& bodies, double d) {
  RigidCloud c;
  c.spacing = d;
  std::int64_t next_id = 0;
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    const std::vector<double> x = geometry::lattice_points(config::to_shape(bodies[b].shape), d, {0.0, 0.0, 0.0},
                                                           geometry::LatticeOrder::Lexicographic);
    for (std::size_t p = 0; p < x.size() / 3; ++p) {
      c.id.push_back(next_id++);
      c.body.push_back(static_cast<int>(b));
    }
    c.x0.insert(c.x0.end(), x.begin(), x.end());
  }
  c.x = c.x0;
  c.v.assign(c.x0.size(), 0.0);
  return c;
}

RigidCloud partition_slabs(const RigidCloud& g, int rank, int n_ranks) {
  std::vector<std::size_t> order(g.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return g.x[3 * a] < g.x[3 * b]; });
  const std::size_t n = g.size();
  const std::size_t begin = n * rank / n_ranks, end = n * (rank + 1) / n_ranks;
  RigidCloud c;
  c.spacing = g.spacing;
  for (std::size_t k = begin; k < end; ++k) {
    const std::size_t p = order[k];
    c.id.push_back(g.id[p]);
    c.body.push_back(g.body[p]);
    for (int d = 0; d < 3; ++d) {
      c.x0.push_back(g.x0[3 * p + d]);
      c.x.push_back(g.x[3 * p + d]);
      c.v.push_back(g.v[3 * p + d]);
    }
  }
  return c;
}

namespace {
// Integral of v(t) = velocity + amplitude cos(2 pi f t + phase) from t0 to t1.
config::Vec3 displacement(const config::MotionSpec& m, double t0, double t1) {
  config::Vec3 dx{};
  const double w = 2 * M_PI * m.frequency;
  for (int k = 0; k < 3; ++k) {
    dx[k] = m.velocity[k] * (t1 - t0);
    if (w > 0)
      dx[k] += m.amplitude[k] * (std::sin(w * t1 + m.phase) - std::sin(w * t0 + m.phase)) / w;
    else
      dx[k] += m.amplitude[k] * std::cos(m.phase) * (t1 - t0);
  }
  return dx;
}
}  // namespace

void set_prescribed_velocity(RigidCloud& c, const std::vector<config::BodySpec>& bodies, double t) {
  for (std::size_t p = 0; p < c.size(); ++p) {
    const config::Vec3 u = bodies[c.body[p]].motion.velocity_at(t);
    for (int k = 0; k < 3; ++k) c.v[3 * p + k] = u[k];
  }
}

void advance_prescribed(RigidCloud& c, const std::vector<config::BodySpec>& bodies, double t, double dt) {
  for (std::size_t p = 0; p < c.size(); ++p) {
    const config::BodySpec& b = bodies[c.body[p]];
    if (b.kind == config::BodyKind::Static) continue;
    const config::Vec3 dx = displacement(b.motion, t, t + dt);
    for (int k = 0; k < 3; ++k) c.x[3 * p + k] += dx[k];
  }
  set_prescribed_velocity(c, bodies, t + dt);
}

bool Box::contains(const Box& in) const {
  if (!in.valid) return true;
  if (!valid) return false;
  for (int k = 0; k < 3; ++k)
    if (in.min[k] < min[k] || in.max[k] > max[k]) return false;
  return true;
}

Box particle_box(const RigidCloud& c, double margin) {
  Box b;
  if (c.size() == 0) return b;
  b.valid = true;
  const double h = 0.5 * c.spacing + margin;
  for (int k = 0; k < 3; ++k) {
    b.min[k] = INFINITY;
    b.max[k] = -INFINITY;
  }
  for (std::size_t p = 0; p < c.size(); ++p)
    for (int k = 0; k < 3; ++k) {
      b.min[k] = std::min(b.min[k], c.x[3 * p + k] - h);
      b.max[k] = std::max(b.max[k], c.x[3 * p + k] + h);
    }
  return b;
}

std::vector<Box> body_boxes(const double* x, const int* body, std::size_t n, double spacing, double margin,
                            std::size_t n_bodies) {
  std::vector<Box> boxes(n_bodies);
  const double h = 0.5 * spacing + margin;
  for (std::size_t p = 0; p < n; ++p) {
    Box& b = boxes[static_cast<std::size_t>(body[p])];
    for (int k = 0; k < 3; ++k) {
      const double lo = x[3 * p + k] - h, hi = x[3 * p + k] + h;
      b.min[k] = b.valid ? std::min(b.min[k], lo) : lo;
      b.max[k] = b.valid ? std::max(b.max[k], hi) : hi;
    }
    b.valid = true;
  }
  return boxes;
}

std::vector<Box> body_boxes(const RigidCloud& c, double margin, std::size_t n_bodies) {
  return body_boxes(c.x.data(), c.body.data(), c.size(), c.spacing, margin, n_bodies);
}

void particle_cell_overlap(const RigidCloud& c, std::size_t n_cells, const double* bb_min,
                           const double* bb_max, double* alpha_v, double* alpha_u_v) {
  std::fill(alpha_v, alpha_v + n_cells, 0.0);
  std::fill(alpha_u_v, alpha_u_v + 3 * n_cells, 0.0);
  if (c.size() == 0 || n_cells == 0) return;

  // Bin particle centres on a grid of edge d_p over the cloud's box (CSR: bin -> particles).
  const double d = c.spacing, h = 0.5 * d;
  const Box box = particle_box(c, 0.0);
  long dims[3];
  for (int k = 0; k < 3; ++k) dims[k] = std::max(1L, static_cast<long>(std::ceil((box.max[k] - box.min[k]) / d)));
  auto bin_of = [&](const double* x, int k) {
    return std::clamp(static_cast<long>(std::floor((x[k] - box.min[k]) / d)), 0L, dims[k] - 1);
  };
  const std::size_t n_bins = static_cast<std::size_t>(dims[0] * dims[1] * dims[2]);
  std::vector<std::size_t> start(n_bins + 1, 0), members(c.size());
  std::vector<std::size_t> bin(c.size());
  for (std::size_t p = 0; p < c.size(); ++p) {
    const double* x = &c.x[3 * p];
    bin[p] = static_cast<std::size_t>((bin_of(x, 0) * dims[1] + bin_of(x, 1)) * dims[2] + bin_of(x, 2));
    ++start[bin[p] + 1];
  }
  std::partial_sum(start.begin(), start.end(), start.begin());
  {
    std::vector<std::size_t> fill(start.begin(), start.end() - 1);
    for (std::size_t p = 0; p < c.size(); ++p) members[fill[bin[p]]++] = p;
  }

  for (std::size_t i = 0; i < n_cells; ++i) {
    const double* lo = bb_min + 3 * i;
    const double* hi = bb_max + 3 * i;
    long b0[3], b1[3];
    bool outside = false;
    for (int k = 0; k < 3; ++k) {
      // A particle can overlap the cell if its centre lies within h of the cell box.
      const double a = lo[k] - h - box.min[k], b = hi[k] + h - box.min[k];
      if (b < 0 || a > dims[k] * d + d) outside = true;
      b0[k] = std::clamp(static_cast<long>(std::floor(a / d)), 0L, dims[k] - 1);
      b1[k] = std::clamp(static_cast<long>(std::floor(b / d)), 0L, dims[k] - 1);
    }
    if (outside) continue;
    double sv = 0, su[3] = {0, 0, 0};
    for (long bx = b0[0]; bx <= b1[0]; ++bx)
      for (long by = b0[1]; by <= b1[1]; ++by)
        for (long bz = b0[2]; bz <= b1[2]; ++bz) {
          const std::size_t q = static_cast<std::size_t>((bx * dims[1] + by) * dims[2] + bz);
          for (std::size_t m = start[q]; m < start[q + 1]; ++m) {
            const std::size_t p = members[m];
            const double* x = &c.x[3 * p];
            double vol = 1;
            for (int k = 0; k < 3 && vol > 0; ++k)
              vol *= std::max(0.0, std::min(hi[k], x[k] + h) - std::max(lo[k], x[k] - h));
            if (vol <= 0) continue;
            sv += vol;
            for (int k = 0; k < 3; ++k) su[k] += c.v[3 * p + k] * vol;
          }
        }
    alpha_v[i] = sv;
    for (int k = 0; k < 3; ++k) alpha_u_v[3 * i + k] = su[k];
  }
}

}  // namespace tfsi::engine
