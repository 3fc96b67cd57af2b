#pragma once
// Small HDF5 helpers shared by the writer and the reader (private to tfsi_output).

#include <hdf5.h>

#include <string>

namespace tfsi::output::detail {

void write_scalar_attribute(hid_t obj, const char* name, hid_t mem_type, const void* value);
// Returns false when the attribute is missing or unreadable.
bool read_scalar_attribute(hid_t obj, const char* name, hid_t mem_type, void* value);

// Closes an HDF5 id on scope exit.
class H5Id {
 public:
  H5Id(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~H5Id() { if (id_ >= 0) close_(id_); }
  H5Id(const H5Id&) = delete;
  H5Id& operator=(const H5Id&) = delete;
  H5Id(H5Id&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  H5Id& operator=(H5Id&&) = delete;
  operator hid_t() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

}  // namespace tfsi::output::detail
