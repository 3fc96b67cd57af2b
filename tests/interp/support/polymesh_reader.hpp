#pragma once
// Minimal ASCII OpenFOAM polyMesh reader (points, faces, owner, neighbour) and the cell geometry
// the interp kernels take: centres and volumes as OpenFOAM computes them, and bounding boxes.
// Test/benchmark support only: the engine gets the same arrays from the OpenFOAM adapter.

#include <cstdint>
#include <string>
#include <vector>

#include "tfsi/interp/lattice.hpp"

namespace tfsi::polymesh {

struct PolyMesh {
  std::vector<double> points;          // 3 per point
  std::vector<std::int64_t> face_ptr;  // n_faces + 1
  std::vector<std::int32_t> face_points;
  std::vector<std::int32_t> owner;      // n_faces
  std::vector<std::int32_t> neighbour;  // n_internal_faces
  std::int32_t n_cells = 0;
  std::size_t n_faces() const { return owner.size(); }
};

/// Read <dir>/constant/polyMesh (or <dir> itself when it holds the files). ASCII, uncompressed;
/// faceList and faceCompactList are both accepted. Throws std::runtime_error with the file name.
PolyMesh read_polymesh(const std::string& dir);

struct CellGeometry {
  std::vector<double> centre, volume, bbox_min, bbox_max;  // interleaved x y z; volume per cell
  std::vector<std::int32_t> n_faces;                       // faces per cell
  interp::CellsView view() const {
    return interp::CellsView{volume.size(), centre.data(), volume.data(), bbox_min.data(), bbox_max.data(), nullptr};
  }
};

/// internalField of an ASCII volScalarField / volVectorField file (uniform or nonuniform List),
/// ncomp = 1 or 3, expanded to n_cells entries (interleaved).
std::vector<double> read_internal_field(const std::string& file, int ncomp, std::size_t n_cells);

/// Face-pyramid decomposition about the mean face centre, as OpenFOAM's primitiveMesh does.
CellGeometry cell_geometry(const PolyMesh& mesh);

}  // namespace tfsi::polymesh
