#include "tfsi/output/checkpoint.hpp"

#include "h5_util.hpp"
#include "tfsi/output/particle_writer.hpp"  // OutputError

#include <hdf5.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

namespace tfsi::output {

namespace fs = std::filesystem;
using detail::H5Id;

namespace {

const char* const kVersion = "tfsi_checkpoint_format_version";

void write_array(hid_t group, const std::string& name, hid_t file_type, hid_t mem_type, std::size_t n,
                 const void* data, const std::string& path) {
  const hsize_t dims[1] = {static_cast<hsize_t>(n)};
  const H5Id space(H5Screate_simple(1, dims, nullptr), H5Sclose);
  const H5Id dset(H5Dcreate2(group, name.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                  H5Dclose);
  if (!dset.ok()) throw OutputError("checkpoint: cannot create dataset " + name + " in " + path);
  if (n > 0 && H5Dwrite(dset, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    throw OutputError("checkpoint: writing dataset " + name + " in " + path + " failed");
}

template <class T>
void read_group(hid_t file, const char* group, hid_t mem_type, std::map<std::string, std::vector<T>>& out,
                const std::string& path) {
  if (H5Lexists(file, group, H5P_DEFAULT) <= 0) return;
  const H5Id g(H5Gopen2(file, group, H5P_DEFAULT), H5Gclose);
  if (!g.ok()) throw OutputError(std::string("checkpoint: cannot open group ") + group + " in " + path);
  H5G_info_t info;
  H5Gget_info(g, &info);
  for (hsize_t k = 0; k < info.nlinks; ++k) {
    char name[256];
    if (H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, k, name, sizeof name, H5P_DEFAULT) < 0)
      throw OutputError(std::string("checkpoint: unreadable entry in ") + group + " of " + path);
    const H5Id d(H5Dopen2(g, name, H5P_DEFAULT), H5Dclose);
    if (!d.ok()) throw OutputError(std::string("checkpoint: cannot open ") + group + "/" + name + " in " + path);
    const H5Id space(H5Dget_space(d), H5Sclose);
    hsize_t dims[1] = {0};
    if (H5Sget_simple_extent_ndims(space) != 1) throw OutputError(std::string("checkpoint: ") + group + "/" + name + " is not 1-D in " + path);
    H5Sget_simple_extent_dims(space, dims, nullptr);
    std::vector<T>& v = out[name];
    v.resize(static_cast<std::size_t>(dims[0]));
    if (!v.empty() && H5Dread(d, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
      throw OutputError(std::string("checkpoint: cannot read ") + group + "/" + name + " in " + path);
  }
}

}  // namespace

void write_checkpoint(const std::string& path, const Checkpoint& c) {
  const fs::path final_path(path);
  const fs::path tmp(path + ".tmp");
  std::error_code ec;
  if (!final_path.parent_path().empty()) fs::create_directories(final_path.parent_path(), ec);
  if (ec) throw OutputError("checkpoint: cannot create folder " + final_path.parent_path().string() + ": " + ec.message());
  try {
    const H5Id file(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
    if (!file.ok()) throw OutputError("checkpoint: cannot create " + tmp.string());
    const std::int64_t version = 1;
    detail::write_scalar_attribute(file, kVersion, H5T_NATIVE_INT64, &version);
    detail::write_scalar_attribute(file, "time", H5T_NATIVE_DOUBLE, &c.time);
    detail::write_scalar_attribute(file, "step", H5T_NATIVE_INT64, &c.step);
    {
      const H5Id type(H5Tcopy(H5T_C_S1), H5Tclose);
      H5Tset_size(type, std::max<std::size_t>(1, c.run.size()));
      const H5Id space(H5Screate(H5S_SCALAR), H5Sclose);
      const H5Id attr(H5Acreate2(file, "run", type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
      const std::string run = c.run.empty() ? std::string(" ") : c.run;
      if (!attr.ok() || H5Awrite(attr, type, run.c_str()) < 0) throw OutputError("checkpoint: cannot write the run name");
    }
    const H5Id real(H5Gcreate2(file, "real", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    const H5Id integer(H5Gcreate2(file, "integer", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    if (!real.ok() || !integer.ok()) throw OutputError("checkpoint: cannot create groups in " + tmp.string());
    for (const auto& [name, v] : c.real)
      write_array(real, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, v.size(), v.data(), tmp.string());
    for (const auto& [name, v] : c.integer)
      write_array(integer, name, H5T_STD_I64LE, H5T_NATIVE_INT64, v.size(), v.data(), tmp.string());
    if (H5Fflush(file, H5F_SCOPE_GLOBAL) < 0) throw OutputError("checkpoint: flushing " + tmp.string() + " failed");
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  fs::rename(tmp, final_path, ec);  // atomic on POSIX
  if (ec) {
    fs::remove(tmp, ec);
    throw OutputError("checkpoint: cannot rename " + tmp.string() + " to " + path + ": " + ec.message());
  }
}

Checkpoint read_checkpoint(const std::string& path) {
  const H5Id file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.ok()) throw OutputError("checkpoint: cannot open " + path);
  std::int64_t version = 0;
  if (!detail::read_scalar_attribute(file, kVersion, H5T_NATIVE_INT64, &version) || version != 1)
    throw OutputError("checkpoint: " + path + " is not a tfsi checkpoint (format version 1)");
  Checkpoint c;
  if (!detail::read_scalar_attribute(file, "time", H5T_NATIVE_DOUBLE, &c.time) ||
      !detail::read_scalar_attribute(file, "step", H5T_NATIVE_INT64, &c.step))
    throw OutputError("checkpoint: " + path + " has no time/step attribute");
  if (H5Aexists(file, "run") > 0) {
    const H5Id attr(H5Aopen(file, "run", H5P_DEFAULT), H5Aclose);
    const H5Id type(H5Aget_type(attr), H5Tclose);
    std::string run(H5Tget_size(type), '\0');
    const H5Id mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem, run.size());
    if (H5Aread(attr, mem, run.data()) >= 0) c.run = run.substr(0, run.find('\0'));
  }
  read_group(file, "real", H5T_NATIVE_DOUBLE, c.real, path);
  read_group(file, "integer", H5T_NATIVE_INT64, c.integer, path);
  return c;
}

std::string checkpoint_path(const std::string& dir, const std::string& run, std::int64_t step) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "_checkpoint_%09lld.h5", static_cast<long long>(step));
  return (fs::path(dir) / (run + buf)).string();
}

std::vector<CheckpointEntry> list_checkpoints(const std::string& dir, const std::string& run) {
  std::vector<CheckpointEntry> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  const std::string prefix = run + "_checkpoint_";
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) != 0 || e.path().extension() != ".h5") continue;
    // Attributes only: cheap, and a damaged file is skipped rather than fatal.
    H5E_auto2_t func;
    void* data;
    H5Eget_auto2(H5E_DEFAULT, &func, &data);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    const H5Id file(H5Fopen(e.path().c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
    CheckpointEntry c{0.0, 0, e.path().string()};
    const bool ok = file.ok() && detail::read_scalar_attribute(file, "time", H5T_NATIVE_DOUBLE, &c.time) &&
                    detail::read_scalar_attribute(file, "step", H5T_NATIVE_INT64, &c.step);
    H5Eset_auto2(H5E_DEFAULT, func, data);
    if (ok) out.push_back(c);
  }
  std::sort(out.begin(), out.end(), [](const CheckpointEntry& a, const CheckpointEntry& b) { return a.time < b.time; });
  return out;
}

int remove_interrupted_checkpoints(const std::string& dir, const std::string& run) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return 0;
  const std::string prefix = run + "_checkpoint_", suffix = ".h5.tmp";
  std::vector<fs::path> stale;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() > prefix.size() + suffix.size() && name.rfind(prefix, 0) == 0 &&
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
      stale.push_back(e.path());
  }
  int removed = 0;
  for (const auto& p : stale) removed += fs::remove(p, ec) ? 1 : 0;
  return removed;
}

}  // namespace tfsi::output
