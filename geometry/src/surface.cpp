// Closed surfaces on CGAL: polygon-soup IO and repair, the surface mesh, its AABB tree and the side-of-mesh test.
#include "tfsi/geometry/surface.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/IO/polygon_soup_io.h>
#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/triangulate_faces.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

namespace tfsi::geometry {

namespace fs = std::filesystem;
namespace PMP = CGAL::Polygon_mesh_processing;
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using Polygon = std::vector<std::size_t>;

struct Surface::Index {
  explicit Index(Mesh m) : mesh(std::move(m)), side(mesh) {}
  Mesh mesh;
  CGAL::Side_of_triangle_mesh<Mesh, Kernel> side;  // builds its AABB tree on the first query
};

Vec3 Placement::apply(const Vec3& x) const {
  const Vec3 s{scale * x[0], scale * x[1], scale * x[2]};
  Vec3 r = s;
  if (rotation_angle_deg != 0.0) {
    const double n = std::sqrt(rotation_axis[0] * rotation_axis[0] + rotation_axis[1] * rotation_axis[1] +
                               rotation_axis[2] * rotation_axis[2]);
    const Vec3 k{rotation_axis[0] / n, rotation_axis[1] / n, rotation_axis[2] / n};
    const double a = rotation_angle_deg * M_PI / 180.0, c = std::cos(a), sn = std::sin(a);
    const double kd = k[0] * s[0] + k[1] * s[1] + k[2] * s[2];
    const Vec3 kx{k[1] * s[2] - k[2] * s[1], k[2] * s[0] - k[0] * s[2], k[0] * s[1] - k[1] * s[0]};
    for (int i = 0; i < 3; ++i) r[i] = s[i] * c + kx[i] * sn + k[i] * kd * (1.0 - c);  // Rodrigues
  }
  return {r[0] + translation[0], r[1] + translation[1], r[2] + translation[2]};
}

std::string Repairs::summary() const {
  std::string s;
  auto add = [&s](const std::string& part) { s += (s.empty() ? "" : ", ") + part; };
  if (duplicate_or_degenerate_removed)
    add(std::to_string(duplicate_or_degenerate_removed) + " duplicate or degenerate triangles removed");
  if (triangles_reoriented) add(std::to_string(triangles_reoriented) + " triangles turned to agree with their neighbours");
  if (non_manifold_vertices_split) add(std::to_string(non_manifold_vertices_split) + " non-manifold vertices split");
  if (holes_filled) {
    char area[32];
    std::snprintf(area, sizeof area, "%.3g", hole_area);
    add(std::to_string(holes_filled) + " hole" + (holes_filled == 1 ? "" : "s") + " closed (" + area + " m^2)");
  }
  if (orientation_reversed) add("normals turned outward");
  return s.empty() ? "none" : s;
}

namespace {

std::string lower_extension(const std::string& path) {
  std::string e = fs::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return e;
}

// Why CGAL could not read an STL file, from its size and first bytes.
std::string stl_diagnosis(const std::string& path, std::uintmax_t size) {
  std::ifstream in(path, std::ios::binary);
  char head[84] = {};
  in.read(head, sizeof head);
  const bool solid = std::strncmp(head, "solid", 5) == 0;
  if (size < 84)
    return std::string("not a valid STL file: ") + (solid ? "an ASCII STL without complete facets" :
                                                           "too short for a binary STL (" + std::to_string(size) +
                                                               " bytes, the header alone is 84)");
  std::uint32_t n = 0;
  std::memcpy(&n, head + 80, 4);
  const std::uintmax_t expected = 84 + 50 * static_cast<std::uintmax_t>(n);
  if (!solid && expected != size)
    return "not a valid STL file: as binary STL its header announces " + std::to_string(n) + " triangles, i.e. " +
           std::to_string(expected) + " bytes, but the file has " + std::to_string(size) + " (truncated or corrupt)";
  return "not a valid STL file (neither its ASCII facets nor its binary records could be read)";
}

void read_soup(const std::string& path, std::vector<Point>& points, std::vector<Polygon>& polygons) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw SurfaceError("surface file not found");
  if (!fs::is_regular_file(path, ec)) throw SurfaceError("is not a regular file");
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw SurfaceError(std::string("cannot open: ") + std::strerror(errno));
  }
  const std::string ext = lower_extension(path);
  if (ext != ".stl" && ext != ".obj" && ext != ".off" && ext != ".ply")
    throw SurfaceError("unknown surface format '" + ext + "' (allowed: .stl, .obj, .off, .ply)");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (size == 0) throw SurfaceError("the file is empty");
  const bool ok = CGAL::IO::read_polygon_soup(path, points, polygons, CGAL::parameters::verbose(false));
  if (!ok) {
    if (ext == ".stl") throw SurfaceError(stl_diagnosis(path, size));
    throw SurfaceError("not a valid " + ext.substr(1) + " file (CGAL's reader rejected it)");
  }
  if (polygons.empty()) throw SurfaceError("the file holds no triangles");
  for (const Point& p : points)
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z()))
      throw SurfaceError("a vertex has a non-finite coordinate");
  for (const Polygon& f : polygons)
    for (std::size_t v : f)
      if (v >= points.size()) throw SurfaceError("a face names vertex " + std::to_string(v) + " of " +
                                                 std::to_string(points.size()));
}

std::shared_ptr<const Surface> build(std::vector<Point> points, std::vector<Polygon> polygons,
                                     const SurfaceOptions& opt) {
  Repairs rep;
  rep.triangles_read = polygons.size();
  PMP::repair_polygon_soup(points, polygons);
  rep.duplicate_or_degenerate_removed = rep.triangles_read - polygons.size();
  if (polygons.empty()) throw SurfaceError("no triangle is left once degenerate and duplicated ones are removed");
  const std::size_t n_points = points.size();
  const std::vector<Polygon> before = polygons;
  PMP::orient_polygon_soup(points, polygons);
  rep.non_manifold_vertices_split = points.size() - n_points;
  // A polygon turned around: the vertex that followed its first one now precedes it (split vertices keep their
  // coordinates, so compare those).
  for (std::size_t i = 0; i < polygons.size() && i < before.size(); ++i) {
    const Polygon &now = polygons[i], &was = before[i];
    const std::size_t n = now.size();
    for (std::size_t k = 0; k < n; ++k)
      if (points[now[k]] == points[was[0]]) {
        if (points[now[(k + 1) % n]] != points[was[1]]) ++rep.triangles_reoriented;
        break;
      }
  }

  Mesh mesh;
  PMP::polygon_soup_to_polygon_mesh(points, polygons, mesh);
  if (!CGAL::is_triangle_mesh(mesh)) PMP::triangulate_faces(mesh);
  const double area_before = PMP::area(mesh);

  std::vector<Mesh::Halfedge_index> borders;
  PMP::extract_boundary_cycles(mesh, std::back_inserter(borders));
  for (const Mesh::Halfedge_index h : borders) {
    std::vector<Mesh::Face_index> patch;
    PMP::triangulate_hole(mesh, h, std::back_inserter(patch));
    for (const Mesh::Face_index f : patch) rep.hole_area += PMP::face_area(f, mesh);
    ++rep.holes_filled;
  }
  if (!CGAL::is_closed(mesh))
    throw SurfaceError("the surface is open and its " + std::to_string(borders.size()) +
                       " boundary loops could not be closed");
  if (rep.hole_area > opt.max_hole_fraction * area_before) {
    char msg[256];
    std::snprintf(msg, sizeof msg,
                  "the surface is open: closing its %zu boundary loop%s would add %.3g %% to its area (at most "
                  "%.3g %% is closed automatically); close the surface before using it",
                  borders.size(), borders.size() == 1 ? "" : "s", 100.0 * rep.hole_area / area_before,
                  100.0 * opt.max_hole_fraction);
    throw SurfaceError(msg);
  }
  const double signed_before = PMP::volume(mesh);
  PMP::orient_to_bound_a_volume(mesh);
  const double volume = PMP::volume(mesh);
  rep.orientation_reversed = volume != signed_before;
  if (!(volume > 0.0)) throw SurfaceError("the surface encloses no volume (flat or degenerate)");

  std::vector<double> tri;
  tri.reserve(9 * mesh.number_of_faces());
  Aabb box{{HUGE_VAL, HUGE_VAL, HUGE_VAL}, {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL}};
  for (const Mesh::Face_index f : mesh.faces())
    for (const Mesh::Vertex_index v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) {
      const Point& p = mesh.point(v);
      const double x[3] = {p.x(), p.y(), p.z()};
      for (int k = 0; k < 3; ++k) {
        tri.push_back(x[k]);
        box.min[k] = std::min(box.min[k], x[k]);
        box.max[k] = std::max(box.max[k], x[k]);
      }
    }
  const double area = PMP::area(mesh);
  auto index = std::make_unique<Surface::Index>(std::move(mesh));
  index->side(Point(box.min[0], box.min[1], box.min[2]));  // builds the tree now, not in a const query
  return std::make_shared<const Surface>(std::move(index), std::move(tri), box, volume, area, rep);
}

std::vector<Polygon> soup_of(const std::vector<double>& t, std::vector<Point>& points) {
  std::vector<Polygon> polygons;
  for (std::size_t i = 0; i + 9 <= t.size(); i += 9) {
    Polygon f;
    for (int v = 0; v < 3; ++v) {
      f.push_back(points.size());
      points.emplace_back(t[i + 3 * v], t[i + 3 * v + 1], t[i + 3 * v + 2]);
    }
    polygons.push_back(std::move(f));
  }
  return polygons;
}

void write_soup(const std::string& path, const std::vector<double>& t, bool binary) {
  std::vector<Point> points;
  std::vector<Polygon> polygons = soup_of(t, points);
  PMP::merge_duplicate_points_in_polygon_soup(points, polygons);
  if (!CGAL::IO::write_polygon_soup(path, points, polygons,
                                    CGAL::parameters::use_binary_mode(binary).stream_precision(17)))
    throw SurfaceError("cannot write " + path);
}

}  // namespace

Surface::Surface(std::unique_ptr<Index> index, std::vector<double> triangles, Aabb box, double volume, double area,
                 Repairs repairs)
    : index_(std::move(index)),
      triangles_(std::move(triangles)),
      box_(box),
      volume_(volume),
      area_(area),
      repairs_(repairs) {}

Surface::~Surface() = default;

std::shared_ptr<const Surface> Surface::from_file(const std::string& path, const Placement& placement,
                                                  const SurfaceOptions& options) {
  std::vector<Point> points;
  std::vector<Polygon> polygons;
  read_soup(path, points, polygons);
  for (Point& p : points) {
    const Vec3 x = placement.apply({p.x(), p.y(), p.z()});
    p = Point(x[0], x[1], x[2]);
  }
  return build(std::move(points), std::move(polygons), options);
}

std::shared_ptr<const Surface> Surface::from_triangles(const std::vector<double>& triangles,
                                                       const SurfaceOptions& options) {
  if (triangles.size() % 9 != 0) throw SurfaceError("triangles: not a multiple of 9 coordinates");
  std::vector<Point> points;
  std::vector<Polygon> polygons = soup_of(triangles, points);
  if (polygons.empty()) throw SurfaceError("no triangles");
  return build(std::move(points), std::move(polygons), options);
}

bool Surface::contains(const Vec3& p) const {
  for (int k = 0; k < 3; ++k)
    if (p[k] < box_.min[k] || p[k] > box_.max[k]) return false;
  return index_->side(Point(p[0], p[1], p[2])) != CGAL::ON_UNBOUNDED_SIDE;
}

void Surface::contains(const double* xyz, std::size_t n, std::uint8_t* inside) const {
  for (std::size_t i = 0; i < n; ++i) inside[i] = contains({xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]});
}

void write_stl_ascii(const std::string& path, const std::vector<double>& t) { write_soup(path, t, false); }
void write_stl_binary(const std::string& path, const std::vector<double>& t) { write_soup(path, t, true); }
void write_obj(const std::string& path, const std::vector<double>& t) { write_soup(path, t, false); }

}  // namespace tfsi::geometry
