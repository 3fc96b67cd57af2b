#include "tfsi/output/particle_writer.hpp"

#include "h5_util.hpp"

#include <algorithm>
#include <cstdio>

namespace tfsi::output {

namespace detail {

void write_scalar_attribute(hid_t obj, const char* name, hid_t mem_type, const void* value) {
  const H5Id space(H5Screate(H5S_SCALAR), H5Sclose);
  const hid_t file_type = H5Tequal(mem_type, H5T_NATIVE_DOUBLE) > 0 ? H5T_IEEE_F64LE : H5T_STD_I64LE;
  const H5Id attr(H5Acreate2(obj, name, file_type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!attr.ok() || H5Awrite(attr, mem_type, value) < 0) {
    throw OutputError(std::string("particle output: cannot write attribute ") + name);
  }
}

bool read_scalar_attribute(hid_t obj, const char* name, hid_t mem_type, void* value) {
  if (H5Aexists(obj, name) <= 0) return false;
  const H5Id attr(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
  return attr.ok() && H5Aread(attr, mem_type, value) >= 0;
}

}  // namespace detail

namespace {

using detail::H5Id;

H5Id open_file(const std::string& path) {
  H5Id f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!f.ok()) throw OutputError("particle output: cannot open " + path);
  return f;
}

// Output group names under /steps, sorted (they are zero-padded indices).
std::vector<std::string> output_groups(hid_t file, const std::string& path) {
  if (H5Lexists(file, "steps", H5P_DEFAULT) <= 0) throw OutputError("particle output: no /steps in " + path);
  const H5Id steps(H5Gopen2(file, "steps", H5P_DEFAULT), H5Gclose);
  H5G_info_t info;
  if (!steps.ok() || H5Gget_info(steps, &info) < 0) throw OutputError("particle output: cannot read /steps in " + path);
  std::vector<std::string> names;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    char buf[256];
    const ssize_t len = H5Lget_name_by_idx(steps, ".", H5_INDEX_NAME, H5_ITER_INC, i, buf, sizeof buf, H5P_DEFAULT);
    if (len > 0) names.emplace_back(buf, static_cast<std::size_t>(len));
  }
  std::sort(names.begin(), names.end());
  return names;
}

// Reads a whole dataset as `mem_type`; returns its components per particle (1 for rank-1).
template <class T>
int read_dataset(hid_t group, const std::string& name, hid_t mem_type, std::vector<T>& out, std::int64_t& n) {
  const H5Id dset(H5Dopen2(group, name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!dset.ok()) throw OutputError("particle output: missing dataset " + name);
  const H5Id space(H5Dget_space(dset), H5Sclose);
  hsize_t dims[2] = {0, 1};
  const int nd = H5Sget_simple_extent_dims(space, dims, nullptr);
  if (nd < 1 || nd > 2) throw OutputError("particle output: dataset " + name + " has rank " + std::to_string(nd));
  n = static_cast<std::int64_t>(dims[0]);
  out.resize(static_cast<std::size_t>(dims[0] * (nd == 2 ? dims[1] : 1)));
  if (!out.empty() && H5Dread(dset, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0) {
    throw OutputError("particle output: cannot read dataset " + name);
  }
  return nd == 2 ? static_cast<int>(dims[1]) : 1;
}

}  // namespace

std::size_t output_count(const std::string& path) {
  const H5Id f = open_file(path);
  return output_groups(f, path).size();
}

std::vector<double> output_times(const std::string& path) {
  const H5Id f = open_file(path);
  std::vector<double> times;
  for (const auto& g : output_groups(f, path)) {
    const H5Id group(H5Gopen2(f, ("steps/" + g).c_str(), H5P_DEFAULT), H5Gclose);
    double t = 0.0;
    if (!group.ok() || !detail::read_scalar_attribute(group, "time", H5T_NATIVE_DOUBLE, &t)) {
      throw OutputError("particle output: /steps/" + g + " has no time attribute in " + path);
    }
    times.push_back(t);
  }
  return times;
}

StepData read_step(const std::string& path, std::size_t index) {
  const H5Id f = open_file(path);
  const auto groups = output_groups(f, path);
  if (index >= groups.size()) {
    throw OutputError("particle output: output " + std::to_string(index) + " requested, " + path + " holds " +
                      std::to_string(groups.size()));
  }
  const std::string gname = "steps/" + groups[index];
  const H5Id group(H5Gopen2(f, gname.c_str(), H5P_DEFAULT), H5Gclose);
  if (!group.ok()) throw OutputError("particle output: cannot open " + gname);
  StepData d;
  if (!detail::read_scalar_attribute(group, "time", H5T_NATIVE_DOUBLE, &d.time) ||
      !detail::read_scalar_attribute(group, "step", H5T_NATIVE_INT64, &d.step)) {
    throw OutputError("particle output: " + gname + " lacks its time/step attributes");
  }
  std::int64_t n = 0, m = 0;
  read_dataset(group, "id", H5T_NATIVE_INT64, d.id, n);
  auto check = [&](const std::string& name, int comps, int want) {
    if (comps != want || m != n) {
      throw OutputError("particle output: " + gname + "/" + name + " has shape (" + std::to_string(m) + ", " +
                        std::to_string(comps) + "), expected (" + std::to_string(n) + ", " + std::to_string(want) + ")");
    }
  };
  check("position", read_dataset(group, "position", H5T_NATIVE_DOUBLE, d.position, m), 3);
  check("velocity", read_dataset(group, "velocity", H5T_NATIVE_DOUBLE, d.velocity, m), 3);
  check("displacement", read_dataset(group, "displacement", H5T_NATIVE_DOUBLE, d.displacement, m), 3);
  check("damage", read_dataset(group, "damage", H5T_NATIVE_DOUBLE, d.damage, m), 1);

  H5G_info_t info;
  H5Gget_info(group, &info);
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    char buf[256];
    const ssize_t len = H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, i, buf, sizeof buf, H5P_DEFAULT);
    if (len <= 0) continue;
    const std::string name(buf, static_cast<std::size_t>(len));
    if (name == "id" || name == "position" || name == "velocity" || name == "displacement" || name == "damage") continue;
    ExtraField e;
    e.name = name;
    e.components = read_dataset(group, name, H5T_NATIVE_DOUBLE, e.values, m);
    if (m != n) throw OutputError("particle output: " + gname + "/" + name + " has " + std::to_string(m) + " rows");
    d.extra.push_back(std::move(e));
  }
  return d;
}

}  // namespace tfsi::output
