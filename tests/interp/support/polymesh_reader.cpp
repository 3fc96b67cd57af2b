#include "polymesh_reader.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace tfsi::polymesh {

namespace {

struct Source {
  std::string name, text, cls;
  const char* p = nullptr;

  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error("polyMesh reader: " + name + ": " + what);
  }
  void skip_ws() {
    for (;;) {
      while (*p && std::isspace(static_cast<unsigned char>(*p))) ++p;
      if (p[0] == '/' && p[1] == '/') {
        while (*p && *p != '\n') ++p;
      } else if (p[0] == '/' && p[1] == '*') {
        const char* e = std::strstr(p + 2, "*/");
        p = e ? e + 2 : p + std::strlen(p);
      } else {
        return;
      }
    }
  }
  void expect(char c) {
    skip_ws();
    if (*p != c) fail(std::string("expected '") + c + "'");
    ++p;
  }
  long integer() {
    skip_ws();
    char* end = nullptr;
    const long v = std::strtol(p, &end, 10);
    if (end == p) fail("expected an integer");
    p = end;
    return v;
  }
  double real() {
    skip_ws();
    char* end = nullptr;
    const double v = std::strtod(p, &end);
    if (end == p) fail("expected a number");
    p = end;
    return v;
  }
};

Source open(const std::string& dir, const char* file) {
  Source s;
  s.name = dir + "/" + file;
  std::ifstream in(s.name, std::ios::binary);
  if (!in) {
    if (std::ifstream(s.name + ".gz")) s.fail("compressed files are not supported; set writeCompression off");
    s.fail("cannot open");
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  s.text = ss.str();
  s.p = s.text.c_str();
  // FoamFile header: check the format, remember the class, skip to the list.
  const char* h = std::strstr(s.p, "FoamFile");
  if (h) {
    const char* close = std::strchr(h, '}');
    if (!close) s.fail("unterminated FoamFile header");
    const std::string header(h, close);
    if (header.find("binary") != std::string::npos) s.fail("binary format is not supported; use writeFormat ascii");
    const auto c = header.find("class");
    if (c != std::string::npos) {
      std::istringstream cs(header.substr(c + 5));
      cs >> s.cls;
      if (!s.cls.empty() && s.cls.back() == ';') s.cls.pop_back();
    }
    s.p = close + 1;
  }
  return s;
}

std::vector<std::int32_t> read_labels(Source& s) {
  const long n = s.integer();
  std::vector<std::int32_t> v(std::size_t(std::max(n, 0L)));
  s.expect('(');
  for (auto& x : v) x = std::int32_t(s.integer());
  s.expect(')');
  return v;
}

}  // namespace

PolyMesh read_polymesh(const std::string& dir_in) {
  std::string dir = dir_in;
  if (!std::ifstream(dir + "/owner")) dir += "/constant/polyMesh";
  PolyMesh m;
  {
    Source s = open(dir, "points");
    const long n = s.integer();
    m.points.resize(3 * std::size_t(std::max(n, 0L)));
    s.expect('(');
    for (long i = 0; i < n; ++i) {
      s.expect('(');
      for (int a = 0; a < 3; ++a) m.points[3 * std::size_t(i) + std::size_t(a)] = s.real();
      s.expect(')');
    }
    s.expect(')');
  }
  {
    Source s = open(dir, "faces");
    if (s.cls == "faceCompactList") {
      const auto offsets = read_labels(s);
      m.face_points = read_labels(s);
      m.face_ptr.assign(offsets.begin(), offsets.end());
    } else {
      const long n = s.integer();
      m.face_ptr.reserve(std::size_t(n) + 1);
      m.face_ptr.push_back(0);
      m.face_points.reserve(4 * std::size_t(n));
      s.expect('(');
      for (long f = 0; f < n; ++f) {
        const long k = s.integer();
        s.expect('(');
        for (long i = 0; i < k; ++i) m.face_points.push_back(std::int32_t(s.integer()));
        s.expect(')');
        m.face_ptr.push_back(std::int64_t(m.face_points.size()));
      }
      s.expect(')');
    }
  }
  {
    Source s = open(dir, "owner");
    m.owner = read_labels(s);
  }
  {
    Source s = open(dir, "neighbour");
    m.neighbour = read_labels(s);
  }
  if (m.face_ptr.size() != m.owner.size() + 1) throw std::runtime_error("polyMesh reader: " + dir + ": faces and owner sizes differ");
  std::int32_t nc = 0;
  for (auto c : m.owner) nc = std::max(nc, c + 1);
  for (auto c : m.neighbour) nc = std::max(nc, c + 1);
  m.n_cells = nc;
  return m;
}

std::vector<double> read_internal_field(const std::string& file, int ncomp, std::size_t n_cells) {
  const auto slash = file.find_last_of('/');
  Source s = open(slash == std::string::npos ? "." : file.substr(0, slash), file.substr(slash + 1).c_str());
  const char* f = std::strstr(s.p, "internalField");
  if (!f) s.fail("no internalField");
  s.p = f + std::strlen("internalField");
  s.skip_ws();
  const std::size_t nc = std::size_t(ncomp);
  std::vector<double> out(n_cells * nc);
  auto value = [&](double* v) {
    if (ncomp == 1) {
      v[0] = s.real();
      return;
    }
    s.expect('(');
    for (std::size_t c = 0; c < nc; ++c) v[c] = s.real();
    s.expect(')');
  };
  if (std::strncmp(s.p, "uniform", 7) == 0) {
    s.p += 7;
    double v[9];
    value(v);
    for (std::size_t i = 0; i < n_cells; ++i)
      for (std::size_t c = 0; c < nc; ++c) out[i * nc + c] = v[c];
    return out;
  }
  if (std::strncmp(s.p, "nonuniform", 10) != 0) s.fail("expected uniform or nonuniform internalField");
  s.p += 10;
  s.skip_ws();
  while (*s.p && !std::isspace(static_cast<unsigned char>(*s.p))) ++s.p;  // List<vector>
  if (std::size_t(s.integer()) != n_cells) s.fail("internalField size differs from the cell count");
  s.expect('(');
  for (std::size_t i = 0; i < n_cells; ++i) value(out.data() + i * nc);
  s.expect(')');
  return out;
}

CellGeometry cell_geometry(const PolyMesh& m) {
  using V3 = std::array<double, 3>;
  const std::size_t nf = m.n_faces(), nc = std::size_t(m.n_cells);
  auto pt = [&](std::int32_t i) { return V3{m.points[3 * std::size_t(i)], m.points[3 * std::size_t(i) + 1], m.points[3 * std::size_t(i) + 2]}; };
  auto cross = [](const V3& a, const V3& b) { return V3{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; };

  // Face centres and area vectors (triangle fan about the mean point).
  std::vector<double> fc(3 * nf), sf(3 * nf);
  for (std::size_t f = 0; f < nf; ++f) {
    const std::int64_t b = m.face_ptr[f], e = m.face_ptr[f + 1];
    const std::int64_t k = e - b;
    V3 mean{0, 0, 0};
    for (std::int64_t i = b; i < e; ++i) {
      const V3 p = pt(m.face_points[std::size_t(i)]);
      for (int a = 0; a < 3; ++a) mean[a] += p[a];
    }
    for (double& x : mean) x /= double(k);
    V3 sumN{0, 0, 0}, sumAc{0, 0, 0};
    double sumA = 0.0;
    for (std::int64_t i = 0; i < k; ++i) {
      const V3 p = pt(m.face_points[std::size_t(b + i)]);
      const V3 q = pt(m.face_points[std::size_t(b + (i + 1) % k)]);
      const V3 n = cross(V3{q[0] - p[0], q[1] - p[1], q[2] - p[2]}, V3{mean[0] - p[0], mean[1] - p[1], mean[2] - p[2]});
      const double a = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      for (int d = 0; d < 3; ++d) {
        sumN[d] += n[d];
        sumAc[d] += a * (p[d] + q[d] + mean[d]);
      }
      sumA += a;
    }
    for (int d = 0; d < 3; ++d) {
      fc[3 * f + std::size_t(d)] = sumA > 1e-300 ? sumAc[d] / (3.0 * sumA) : mean[d];
      sf[3 * f + std::size_t(d)] = 0.5 * sumN[d];
    }
  }

  CellGeometry g;
  g.centre.assign(3 * nc, 0.0);
  g.volume.assign(nc, 0.0);
  g.bbox_min.assign(3 * nc, std::numeric_limits<double>::infinity());
  g.bbox_max.assign(3 * nc, -std::numeric_limits<double>::infinity());
  g.n_faces.assign(nc, 0);
  std::vector<double> est(3 * nc, 0.0);
  const std::size_t nint = m.neighbour.size();
  auto each_cell_of = [&](std::size_t f, auto&& fn) {
    fn(std::size_t(m.owner[f]), true);
    if (f < nint) fn(std::size_t(m.neighbour[f]), false);
  };
  for (std::size_t f = 0; f < nf; ++f)
    each_cell_of(f, [&](std::size_t c, bool) {
      ++g.n_faces[c];
      for (int d = 0; d < 3; ++d) est[3 * c + std::size_t(d)] += fc[3 * f + std::size_t(d)];
      for (std::int64_t i = m.face_ptr[f]; i < m.face_ptr[f + 1]; ++i) {
        const std::size_t p = std::size_t(m.face_points[std::size_t(i)]);
        for (std::size_t d = 0; d < 3; ++d) {
          g.bbox_min[3 * c + d] = std::min(g.bbox_min[3 * c + d], m.points[3 * p + d]);
          g.bbox_max[3 * c + d] = std::max(g.bbox_max[3 * c + d], m.points[3 * p + d]);
        }
      }
    });
  for (std::size_t c = 0; c < nc; ++c)
    for (std::size_t d = 0; d < 3; ++d) est[3 * c + d] /= std::max(1, g.n_faces[c]);
  // Pyramids on each face with apex at the estimated centre.
  for (std::size_t f = 0; f < nf; ++f)
    each_cell_of(f, [&](std::size_t c, bool own) {
      double v3 = 0.0;
      for (std::size_t d = 0; d < 3; ++d) v3 += sf[3 * f + d] * (fc[3 * f + d] - est[3 * c + d]);
      if (!own) v3 = -v3;
      for (std::size_t d = 0; d < 3; ++d) g.centre[3 * c + d] += v3 * (0.75 * fc[3 * f + d] + 0.25 * est[3 * c + d]);
      g.volume[c] += v3;
    });
  for (std::size_t c = 0; c < nc; ++c) {
    for (std::size_t d = 0; d < 3; ++d)
      g.centre[3 * c + d] = std::fabs(g.volume[c]) > 1e-300 ? g.centre[3 * c + d] / g.volume[c] : est[3 * c + d];
    g.volume[c] /= 3.0;
  }
  return g;
}

}  // namespace tfsi::polymesh
