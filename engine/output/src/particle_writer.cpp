#include "tfsi/output/particle_writer.hpp"

#include "h5_util.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

namespace tfsi::output {

namespace fs = std::filesystem;

namespace {

struct FieldMeta {
  std::string name;
  int components;
  bool integer;
};

struct OutputMeta {
  double time;
  std::int64_t step;
  std::int64_t count;  // global
  std::vector<FieldMeta> fields;
};

const char* const kStandard[] = {"id", "position", "velocity", "displacement", "damage"};

bool valid_name(const std::string& s) {
  if (s.empty() || s == "." || s == "..") return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '.' ||
           c == '-';
  });
}

// Problems a rank can see in its own input; "" when fine.
std::string check_local(const ParticleView& v) {
  if (v.count > 0 && (!v.id || !v.position || !v.velocity || !v.displacement || !v.damage)) {
    return "a standard field pointer is null with count " + std::to_string(v.count);
  }
  std::set<std::string> names(std::begin(kStandard), std::end(kStandard));
  for (const auto& f : v.extra) {
    if (!valid_name(f.name)) return "extra field name '" + f.name + "' must match [A-Za-z0-9_.-]+";
    if (!names.insert(f.name).second) return "extra field name '" + f.name + "' is used twice or is a standard field";
    if (f.components != 1 && f.components != 3 && f.components != 9) {
      return "extra field '" + f.name + "' has " + std::to_string(f.components) + " components (allowed: 1, 3, 9)";
    }
    if (v.count > 0 && !f.data) return "extra field '" + f.name + "' has a null pointer";
  }
  return {};
}

// What every rank must agree on for one output.
std::string signature(double time, std::int64_t step, const ParticleView& v) {
  std::ostringstream s;
  s.precision(17);
  s << time << '|' << step;
  for (const auto& f : v.extra) s << '|' << f.name << ':' << f.components;
  return s.str();
}

// Shortest text that reads back to exactly v.
std::string exact(double v) {
  std::string best;
  char buf[64];
  for (int prec = 1; prec <= 17; ++prec) {
    std::snprintf(buf, sizeof buf, "%.*g", prec, v);
    if (std::strtod(buf, nullptr) == v && (best.empty() || std::strlen(buf) < best.size())) best = buf;
  }
  return best.empty() ? std::string(buf) : best;
}

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string step_name(std::size_t k) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06zu", k);
  return buf;
}

std::string xdmf_text(const std::string& h5_file, const std::vector<OutputMeta>& outputs) {
  std::ostringstream x;
  const std::string h5 = xml_escape(h5_file);
  x << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"2.0\">\n  <Domain>\n"
    << "    <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    const auto& o = outputs[k];
    const std::string g = "/steps/" + step_name(k);
    auto item = [&](const std::string& name, int comps, bool integer) {
      std::ostringstream d;
      d << "<DataItem Dimensions=\"" << o.count << (comps > 1 ? " " + std::to_string(comps) : "") << "\" NumberType=\""
        << (integer ? "Int" : "Float") << "\" Precision=\"8\" Format=\"HDF\">" << h5 << ":" << g << "/" << name
        << "</DataItem>";
      return d.str();
    };
    x << "      <Grid Name=\"" << step_name(k) << "\" GridType=\"Uniform\">\n"
      << "        <Time Value=\"" << exact(o.time) << "\"/>\n"
      << "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << o.count << "\"/>\n"
      << "        <Geometry GeometryType=\"XYZ\">\n          " << item("position", 3, false) << "\n        </Geometry>\n";
    for (const auto& f : o.fields) {
      if (f.name == "position") continue;
      const char* type = f.components == 1 ? "Scalar" : f.components == 3 ? "Vector" : "Tensor";
      x << "        <Attribute Name=\"" << xml_escape(f.name) << "\" AttributeType=\"" << type << "\" Center=\"Node\">\n"
        << "          " << item(f.name, f.components, f.integer) << "\n        </Attribute>\n";
    }
    x << "      </Grid>\n";
  }
  x << "    </Grid>\n  </Domain>\n</Xdmf>\n";
  return x.str();
}

// Throws on every rank when any rank reports a problem (msg non-empty), with the message of the
// lowest such rank.
void agree(MPI_Comm comm, const std::string& msg) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  int mine = msg.empty() ? size : rank, first = size;
  MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, comm);
  if (first == size) return;
  int len = static_cast<int>(msg.size());
  MPI_Bcast(&len, 1, MPI_INT, first, comm);
  std::string text = msg;
  text.resize(static_cast<std::size_t>(len));
  MPI_Bcast(text.data(), len, MPI_CHAR, first, comm);
  throw OutputError("particle output: " + text + (size > 1 ? " (reported by rank " + std::to_string(first) + ")" : ""));
}

}  // namespace

struct ParticleWriter::Impl {
  MPI_Comm comm = MPI_COMM_NULL;
  int rank = 0;
  std::string path;
  hid_t file = -1;
  bool closed = false;
  std::vector<OutputMeta> outputs;

  void create_file();
  void write_field(hid_t group, const FieldMeta& f, std::int64_t n_global, std::int64_t offset,
                   std::size_t n_local, const void* data);
  void write_xdmf() const;
  // Checks this rank's view and that every rank writes the same time, step and fields; throws on all ranks.
  void agree_on_layout(double time, std::int64_t step, const ParticleView& v) const;
  // Rows of this rank start after those of lower ranks: its offset and the global count.
  void layout(std::size_t n_local, std::int64_t& offset, std::int64_t& n_global) const;
  void flush() const;
  // Durable on disk, then listed in the sidecar (rank 0): a crash after this leaves every output readable.
  void publish() const;
};

// Parallel file access: MPI-IO, collective metadata, locking that does not fail on NFS or Lustre.
static hid_t parallel_access(MPI_Comm comm) {
  const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  H5Pset_fapl_mpio(fapl, comm, MPI_INFO_NULL);
  H5Pset_all_coll_metadata_ops(fapl, 1);
  H5Pset_coll_metadata_write(fapl, 1);
  H5Pset_file_locking(fapl, 1, 1);
  return fapl;
}

// The fields of one output group (standard ones first, then the extras in name order), and its particle count.
static void read_fields(hid_t group, OutputMeta& meta) {
  std::vector<FieldMeta> extra;
  H5G_info_t ginfo;
  H5Gget_info(group, &ginfo);
  for (hsize_t d = 0; d < ginfo.nlinks; ++d) {
    char dn[256];
    H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, d, dn, sizeof dn, H5P_DEFAULT);
    const detail::H5Id ds(H5Dopen2(group, dn, H5P_DEFAULT), H5Dclose);
    const detail::H5Id sp(H5Dget_space(ds), H5Sclose);
    hsize_t dims[2] = {0, 1};
    const int nd = H5Sget_simple_extent_dims(sp, dims, nullptr);
    const FieldMeta f{dn, nd == 2 ? static_cast<int>(dims[1]) : 1, std::string(dn) == "id"};
    if (f.name == "id") meta.count = static_cast<std::int64_t>(dims[0]);
    if (std::find(std::begin(kStandard), std::end(kStandard), f.name) == std::end(kStandard)) extra.push_back(f);
  }
  meta.fields = {{"id", 1, true}, {"position", 3, false}, {"velocity", 3, false}, {"displacement", 3, false},
                 {"damage", 1, false}};
  meta.fields.insert(meta.fields.end(), extra.begin(), extra.end());
}

void ParticleWriter::Impl::agree_on_layout(double time, std::int64_t step, const ParticleView& v) const {
  std::string err = check_local(v);
  const std::string sig = signature(time, step, v);
  int len = static_cast<int>(sig.size());
  MPI_Bcast(&len, 1, MPI_INT, 0, comm);
  std::string root_sig(static_cast<std::size_t>(len), '\0');
  if (rank == 0) root_sig = sig;
  MPI_Bcast(root_sig.data(), len, MPI_CHAR, 0, comm);
  if (err.empty() && root_sig != sig) {
    err = "ranks disagree on time, step or extra fields (rank 0: " + root_sig + ", rank " + std::to_string(rank) +
          ": " + sig + ")";
  }
  agree(comm, err);
}

void ParticleWriter::Impl::layout(std::size_t n, std::int64_t& offset, std::int64_t& n_global) const {
  const std::int64_t n_local = static_cast<std::int64_t>(n);
  offset = 0;
  MPI_Exscan(&n_local, &offset, 1, MPI_INT64_T, MPI_SUM, comm);
  if (rank == 0) offset = 0;
  MPI_Allreduce(&n_local, &n_global, 1, MPI_INT64_T, MPI_SUM, comm);
}

void ParticleWriter::Impl::flush() const {
  if (H5Fflush(file, H5F_SCOPE_GLOBAL) < 0) throw OutputError("particle output: flushing " + path + " failed");
}

void ParticleWriter::Impl::publish() const {
  flush();
  std::string err;
  if (rank == 0) {
    try {
      write_xdmf();
    } catch (const std::exception& e) {
      err = e.what();
      const std::string prefix = "particle output: ";
      if (err.rfind(prefix, 0) == 0) err.erase(0, prefix.size());
    }
  }
  agree(comm, err);
}

ParticleWriter::ParticleWriter(MPI_Comm comm, std::string h5_path) : impl_(std::make_unique<Impl>()) {
  MPI_Comm_dup(comm, &impl_->comm);
  MPI_Comm_rank(impl_->comm, &impl_->rank);
  impl_->path = std::move(h5_path);
}

ParticleWriter::~ParticleWriter() {
  try {
    close();
  } catch (...) {
  }
}

std::size_t ParticleWriter::outputs_written() const { return impl_->outputs.size(); }
const std::string& ParticleWriter::h5_path() const { return impl_->path; }
std::string ParticleWriter::xdmf_path() const { return fs::path(impl_->path).replace_extension(".xdmf").string(); }

void ParticleWriter::Impl::create_file() {
  std::string err;
  if (rank == 0) {
    const fs::path parent = fs::path(path).parent_path();
    std::error_code ec;
    if (!parent.empty()) fs::create_directories(parent, ec);
    if (ec) err = "cannot create folder " + parent.string() + ": " + ec.message();
    // A sidecar left by an earlier run would point at datasets the truncated file no longer has.
    fs::remove(fs::path(path).replace_extension(".xdmf"), ec);
  }
  agree(comm, err);

  const hid_t fapl = parallel_access(comm);
  file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  H5Pclose(fapl);
  if (file < 0) throw OutputError("particle output: cannot create HDF5 file " + path);
  const std::int64_t format_version = 1;
  detail::write_scalar_attribute(file, "tfsi_particle_format_version", H5T_NATIVE_INT64, &format_version);
  const hid_t steps = H5Gcreate2(file, "steps", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (steps < 0) throw OutputError("particle output: cannot create /steps in " + path);
  H5Gclose(steps);
}

void ParticleWriter::Impl::write_field(hid_t group, const FieldMeta& f, std::int64_t n_global, std::int64_t offset,
                                       std::size_t n_local, const void* data) {
  using detail::H5Id;
  const int rank_dims = f.components == 1 ? 1 : 2;
  const hsize_t dims[2] = {static_cast<hsize_t>(n_global), static_cast<hsize_t>(f.components)};
  const H5Id fspace(H5Screate_simple(rank_dims, dims, nullptr), H5Sclose);
  const H5Id dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  H5Pset_fill_time(dcpl, H5D_FILL_TIME_NEVER);
  const H5Id dset(H5Dcreate2(group, f.name.c_str(), f.integer ? H5T_STD_I64LE : H5T_IEEE_F64LE, fspace, H5P_DEFAULT,
                             dcpl, H5P_DEFAULT),
                  H5Dclose);
  if (!dset.ok()) throw OutputError("particle output: cannot create dataset " + f.name + " in " + path);
  if (n_global == 0) return;  // an empty dataset has no storage to write to

  const hsize_t start[2] = {static_cast<hsize_t>(offset), 0};
  const hsize_t count[2] = {static_cast<hsize_t>(n_local), static_cast<hsize_t>(f.components)};
  const H5Id mspace(H5Screate_simple(rank_dims, count, nullptr), H5Sclose);
  if (n_local > 0) {
    H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start, nullptr, count, nullptr);
  } else {
    H5Sselect_none(fspace);
    H5Sselect_none(mspace);
  }
  const H5Id dxpl(H5Pcreate(H5P_DATASET_XFER), H5Pclose);
  H5Pset_dxpl_mpio(dxpl, H5FD_MPIO_COLLECTIVE);
  static const double dummy = 0.0;
  const hid_t type = f.integer ? H5T_NATIVE_INT64 : H5T_NATIVE_DOUBLE;
  if (H5Dwrite(dset, type, mspace, fspace, dxpl, data ? data : &dummy) < 0) {
    throw OutputError("particle output: writing dataset " + f.name + " in " + path + " failed");
  }
}

void ParticleWriter::Impl::write_xdmf() const {
  const fs::path x = fs::path(path).replace_extension(".xdmf");
  const fs::path tmp = fs::path(x.string() + ".tmp");
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << xdmf_text(fs::path(path).filename().string(), outputs);
    out.flush();
    if (!out) throw OutputError("particle output: cannot write " + tmp.string());
  }
  std::error_code ec;
  fs::rename(tmp, x, ec);  // atomic replace on POSIX
  if (ec) throw OutputError("particle output: cannot rename " + tmp.string() + " to " + x.string() + ": " + ec.message());
}

void ParticleWriter::write(double time, std::int64_t step, const ParticleView& v) {
  Impl& m = *impl_;
  if (m.closed) throw OutputError("particle output: write() after close() on " + m.path);

  m.agree_on_layout(time, step, v);  // before anything touches the file

  if (m.file < 0) m.create_file();

  std::int64_t offset = 0, n_global = 0;
  m.layout(v.count, offset, n_global);

  OutputMeta meta{time, step, n_global, {}};
  meta.fields = {{"id", 1, true}, {"position", 3, false}, {"velocity", 3, false}, {"displacement", 3, false},
                 {"damage", 1, false}};
  std::vector<const void*> data = {v.id, v.position, v.velocity, v.displacement, v.damage};
  for (const auto& f : v.extra) {
    meta.fields.push_back({f.name, f.components, false});
    data.push_back(f.data);
  }

  const std::string gname = "/steps/" + step_name(m.outputs.size());
  {
    const detail::H5Id group(H5Gcreate2(m.file, gname.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    if (!group.ok()) throw OutputError("particle output: cannot create group " + gname + " in " + m.path);
    detail::write_scalar_attribute(group, "time", H5T_NATIVE_DOUBLE, &time);
    detail::write_scalar_attribute(group, "step", H5T_NATIVE_INT64, &step);
    for (std::size_t i = 0; i < meta.fields.size(); ++i) {
      m.write_field(group, meta.fields[i], n_global, offset, v.count, data[i]);
    }
  }

  m.outputs.push_back(std::move(meta));
  m.publish();
}

void ParticleWriter::write_table(const std::string& name, const TableView& v) {
  Impl& m = *impl_;
  if (m.closed) throw OutputError("particle output: write_table() after close() on " + m.path);
  std::string err;
  if (v.count > 0 && !v.id) err = "table " + name + ": null id with count " + std::to_string(v.count);
  for (const auto& c : v.columns)
    if (v.count > 0 && !c.data) err = "table " + name + ": column " + c.name + " has a null pointer";
  agree(m.comm, err);
  if (m.file < 0) m.create_file();
  std::int64_t offset = 0, n_global = 0;
  m.layout(v.count, offset, n_global);
  const std::string gname = "/" + name;
  if (H5Lexists(m.file, gname.c_str(), H5P_DEFAULT) > 0) H5Ldelete(m.file, gname.c_str(), H5P_DEFAULT);
  {
    const detail::H5Id group(H5Gcreate2(m.file, gname.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    if (!group.ok()) throw OutputError("particle output: cannot create group " + gname + " in " + m.path);
    m.write_field(group, {"id", 1, true}, n_global, offset, v.count, v.id);
    for (const auto& c : v.columns) m.write_field(group, {c.name, c.components, false}, n_global, offset, v.count, c.data);
  }
  m.flush();
}

double ParticleWriter::last_output_time() const {
  return impl_->outputs.empty() ? -std::numeric_limits<double>::infinity() : impl_->outputs.back().time;
}

void ParticleWriter::resume(double keep_until) {
  Impl& m = *impl_;
  if (m.file >= 0 || m.closed) throw OutputError("particle output: resume() after the first write() on " + m.path);
  int exists = 0;
  if (m.rank == 0) exists = fs::exists(m.path) ? 1 : 0;
  MPI_Bcast(&exists, 1, MPI_INT, 0, m.comm);
  if (!exists) return;

  const hid_t fapl = parallel_access(m.comm);
  m.file = H5Fopen(m.path.c_str(), H5F_ACC_RDWR, fapl);
  H5Pclose(fapl);
  if (m.file < 0) throw OutputError("particle output: cannot reopen " + m.path + " to continue it (restart)");
  const detail::H5Id steps(H5Gopen2(m.file, "steps", H5P_DEFAULT), H5Gclose);
  if (!steps.ok()) throw OutputError("particle output: " + m.path + " has no /steps group; not a tfsi particle file");
  H5G_info_t info;
  H5Gget_info(steps, &info);
  const double tol = 1e-9 * std::max(1.0, std::fabs(keep_until));
  std::vector<std::string> drop;
  for (hsize_t k = 0; k < info.nlinks; ++k) {
    const std::string name = step_name(static_cast<std::size_t>(k));
    if (H5Lexists(steps, name.c_str(), H5P_DEFAULT) <= 0)
      throw OutputError("particle output: " + m.path + " misses /steps/" + name + " (outputs must be contiguous)");
    const detail::H5Id g(H5Gopen2(steps, name.c_str(), H5P_DEFAULT), H5Gclose);
    OutputMeta meta{0.0, 0, 0, {}};
    if (!detail::read_scalar_attribute(g, "time", H5T_NATIVE_DOUBLE, &meta.time) ||
        !detail::read_scalar_attribute(g, "step", H5T_NATIVE_INT64, &meta.step))
      throw OutputError("particle output: /steps/" + name + " of " + m.path + " has no time/step attribute");
    if (!drop.empty() || meta.time > keep_until + tol) {
      drop.push_back(name);
      continue;
    }
    read_fields(g, meta);
    m.outputs.push_back(std::move(meta));
  }
  for (const std::string& name : drop)
    if (H5Ldelete(steps, name.c_str(), H5P_DEFAULT) < 0)
      throw OutputError("particle output: cannot remove /steps/" + name + " from " + m.path);
  m.publish();
}

void ParticleWriter::close() {
  Impl& m = *impl_;
  if (m.closed) return;
  m.closed = true;
  if (m.file >= 0) {
    H5Fclose(m.file);
    m.file = -1;
  }
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (m.comm != MPI_COMM_NULL && !finalized) MPI_Comm_free(&m.comm);
}

}  // namespace tfsi::output
