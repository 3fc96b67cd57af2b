#pragma once
// Closed triangulated surfaces (a clot or a vessel from a segmentation): read from STL (ASCII or binary), OBJ,
// OFF or PLY, placed (scale, rotation, translation), repaired, and queried for the points they enclose.
//
// Repairs (each counted in Repairs): exactly coincident vertices merged; degenerate and duplicated triangles
// removed (also duplicates of opposite orientation); orientation made consistent, non-manifold vertices and
// edges split apart (CGAL orient_polygon_soup); holes closed by a minimal-area triangulation (CGAL
// triangulate_hole) when the patches add at most `max_hole_fraction` of the surface's area, else an error;
// normals turned outward (CGAL orient_to_bound_a_volume). The inside test is CGAL's Side_of_triangle_mesh
// (exact predicates, ray parity on an AABB tree), which needs the closed surface the repairs make.
#include "tfsi/geometry/shape.hpp"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace tfsi::geometry {

// A problem with a surface file or its triangles; what() says what is wrong (without the file name).
class SurfaceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// x_placed = R(axis, angle) (scale x_file) + translation: scale first, then the rotation about the origin by
// angle_deg degrees (right hand) about axis, then the translation.
struct Placement {
  double scale = 1.0;
  Vec3 rotation_axis{0.0, 0.0, 1.0};
  double rotation_angle_deg = 0.0;
  Vec3 translation{};
  Vec3 apply(const Vec3& x) const;
};

struct Repairs {
  std::size_t triangles_read = 0;
  std::size_t duplicate_or_degenerate_removed = 0;  // triangles
  std::size_t triangles_reoriented = 0;  // turned to agree with their neighbours
  std::size_t non_manifold_vertices_split = 0;
  std::size_t holes_filled = 0;
  double hole_area = 0.0;  // area of the patches that closed them
  bool orientation_reversed = false;  // whole components were turned to face outward
  bool any() const {
    return duplicate_or_degenerate_removed || triangles_reoriented || non_manifold_vertices_split || holes_filled ||
           orientation_reversed;
  }
  std::string summary() const;  // "none" or e.g. "2 holes filled (1.2e-8 m^2), 4 duplicate triangles removed"
};

struct SurfaceOptions {
  double max_hole_fraction = 0.05;  // patches over holes may add at most this fraction of the area
};

class Surface {
 public:
  // Reads the file (format from the extension: .stl, .obj, .off, .ply), places and repairs it.
  static std::shared_ptr<const Surface> from_file(const std::string& path, const Placement& placement = {},
                                                  const SurfaceOptions& options = {});
  // From triangles t0 = (x0 y0 z0 x1 y1 z1 x2 y2 z2), t1, ... (flat, 9 doubles each).
  static std::shared_ptr<const Surface> from_triangles(const std::vector<double>& triangles,
                                                       const SurfaceOptions& options = {});

  bool contains(const Vec3& p) const;  // inside or on the surface
  void contains(const double* xyz, std::size_t n, std::uint8_t* inside) const;
  Aabb bounding_box() const { return box_; }
  double enclosed_volume() const { return volume_; }
  double area() const { return area_; }
  std::size_t triangle_count() const { return triangles_.size() / 9; }
  const std::vector<double>& triangles() const { return triangles_; }  // after repair, outward, flat
  const Repairs& repairs() const { return repairs_; }

  struct Index;  // the closed mesh and its search tree (CGAL), private to surface.cpp
  Surface(std::unique_ptr<Index> index, std::vector<double> triangles, Aabb box, double volume, double area,
          Repairs repairs);
  ~Surface();
  Surface(const Surface&) = delete;
  Surface& operator=(const Surface&) = delete;

 private:
  std::unique_ptr<Index> index_;
  std::vector<double> triangles_;
  Aabb box_;
  double volume_ = 0.0, area_ = 0.0;
  Repairs repairs_;
};

// Writers for tests, benchmarks and scripts: triangles flat as in from_triangles.
void write_stl_ascii(const std::string& path, const std::vector<double>& triangles);
void write_stl_binary(const std::string& path, const std::vector<double>& triangles);
void write_obj(const std::string& path, const std::vector<double>& triangles);

}  // namespace tfsi::geometry
