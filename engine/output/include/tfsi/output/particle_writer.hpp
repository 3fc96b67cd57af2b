#pragma once
// Particle output: one parallel HDF5 file per run, written collectively by the engine ranks, plus an
// XDMF sidecar that ParaView opens directly.
//
// File layout (output index k = 0, 1, ... as six digits):
//   /                        attribute tfsi_particle_format_version (int64) = 1
//   /steps/NNNNNN            group, attributes: time (double, s), step (int64, solver step number)
//     id            int64   [n]
//     position      double  [n, 3]
//     velocity      double  [n, 3]
//     displacement  double  [n, 3]
//     damage        double  [n]
//     <extra>       double  [n] or [n, 3] or [n, 9]
//   /<table>/                optional tables written by write_table (e.g. /exits: the particles that left the
//                            fluid domain), columns id int64 [m] and double [m] or [m, k]
// n is the global particle count of that output; rank r's particles follow those of ranks < r.

#include <mpi.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace tfsi::output {

class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A per-particle field beyond the standard ones: `components` doubles per particle, interleaved.
struct FieldView {
  std::string name;           // HDF5 dataset name: [A-Za-z0-9_.-]+, not a standard field name
  const double* data = nullptr;
  int components = 1;         // 1 (scalar), 3 (vector) or 9 (tensor, row-major)
};

// This rank's particles at one output time (non-owning; pointers may be null when count == 0).
struct ParticleView {
  std::size_t count = 0;
  const std::int64_t* id = nullptr;        // count
  const double* position = nullptr;        // 3 * count, x0 y0 z0 x1 ...
  const double* velocity = nullptr;        // 3 * count
  const double* displacement = nullptr;    // 3 * count
  const double* damage = nullptr;          // count
  std::vector<FieldView> extra;            // same names, order and components on every rank
};

// Rows of a table beyond the outputs (the particles that left the fluid domain, say), this rank's part: an id per
// row and columns of `components` doubles per row.
struct TableView {
  std::size_t count = 0;
  const std::int64_t* id = nullptr;
  std::vector<FieldView> columns;
};

class ParticleWriter {
 public:
  // Stores the communicator (duplicated) and the path only: nothing is created on disk until the
  // first write(). The .xdmf sidecar is h5_path with its extension replaced by ".xdmf".
  // Collective over comm.
  ParticleWriter(MPI_Comm comm, std::string h5_path);
  ~ParticleWriter();  // calls close(): collective; destroy (or close) before MPI_Finalize
  ParticleWriter(const ParticleWriter&) = delete;
  ParticleWriter& operator=(const ParticleWriter&) = delete;

  // Appends output /steps/NNNNNN. Collective: every rank of comm calls it with the same time, step
  // and extra-field layout (checked; throws OutputError on all ranks if they differ). The first call
  // creates the parent folder and the file (truncating an existing one, removing a stale sidecar).
  // On return the file is flushed and the XDMF sidecar rewritten (rank 0, atomically), so a crash
  // after this call leaves every output written so far readable.
  void write(double time, std::int64_t step, const ParticleView& local);

  // Writes the table /<name>/ (id, then the columns; rank r's rows after those of ranks < r), replacing the one
  // of an earlier call. Collective, same column layout on every rank; flushed on return.
  void write_table(const std::string& name, const TableView& local);

  // Restart: continue the existing file instead of truncating it. Keeps the outputs whose time is at most
  // keep_until (relative tolerance 1e-9), unlinks the later ones (written after the checkpoint by the
  // interrupted run), rewrites the sidecar, and makes later write() calls append. A missing file is
  // created on the first write() as usual. Collective; call before the first write().
  void resume(double keep_until);
  // Time of the last output in the file (after resume() or write()), or -infinity when there is none.
  double last_output_time() const;

  // Closes the file (collective); later write() calls throw. Idempotent.
  void close();

  std::size_t outputs_written() const;
  const std::string& h5_path() const;
  std::string xdmf_path() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// ---- Serial reader (tests, post-processing). Opens the file read-only without MPI. ----
struct ExtraField {
  std::string name;
  int components = 1;
  std::vector<double> values;  // n * components
};

struct StepData {
  double time = 0.0;
  std::int64_t step = 0;
  std::vector<std::int64_t> id;       // n
  std::vector<double> position;       // 3n
  std::vector<double> velocity;       // 3n
  std::vector<double> displacement;   // 3n
  std::vector<double> damage;         // n
  std::vector<ExtraField> extra;      // in dataset-name order
  std::size_t count() const { return id.size(); }
};

// Number of outputs in the file.
std::size_t output_count(const std::string& h5_path);
// Output times, in output order.
std::vector<double> output_times(const std::string& h5_path);
// Output number `output_index` (0-based); throws OutputError when out of range or malformed.
StepData read_step(const std::string& h5_path, std::size_t output_index);

}  // namespace tfsi::output
