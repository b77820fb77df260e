#pragma once
// Thin RAII layer over the HDF5 C API: handles that close themselves, and the
// few operations run.h5 needs (fixed-size and extendible datasets, string and
// number attributes, reading back). Every failed call throws H5Error with the
// file and object it was about.
#include <hdf5.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace talus::io::h5 {

class H5Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Owns one hid_t and closes it with the matching H5*close.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer closer, const std::string& what);
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& other) noexcept;
  Handle& operator=(Handle&& other) noexcept;
  ~Handle();
  hid_t id() const { return id_; }
  bool valid() const { return id_ >= 0; }
  void close();
  // Gives up ownership without closing (after the caller closed it and checked the status).
  hid_t release() { const hid_t id = id_; id_ = -1; return id; }

 private:
  hid_t id_ = -1;
  Closer closer_ = nullptr;
};

Handle create_file(const std::string& path);  // truncates
Handle open_file(const std::string& path, bool writable);
Handle create_group(hid_t parent, const std::string& name);
Handle open_group(hid_t parent, const std::string& name);
bool exists(hid_t parent, const std::string& path);

// Type tags for the element types used.
template <class T>
hid_t native_type();
template <>
inline hid_t native_type<double>() { return H5T_NATIVE_DOUBLE; }
template <>
inline hid_t native_type<std::int64_t>() { return H5T_NATIVE_INT64; }
template <>
inline hid_t native_type<std::int32_t>() { return H5T_NATIVE_INT32; }

// A dataset of fixed shape `dims` filled from `data` (row-major).
template <class T>
void write_dataset(hid_t parent, const std::string& name, const std::vector<hsize_t>& dims, const std::vector<T>& data);

// A dataset whose first dimension grows: rows of shape `row_dims` appended one block at a time.
class ExtendibleDataset {
 public:
  ExtendibleDataset() = default;
  ExtendibleDataset(hid_t parent, const std::string& name, hid_t type, std::vector<hsize_t> row_dims,
                    hsize_t rows_per_chunk);
  // An existing extendible dataset (a resumed run.h5), its rows kept.
  static ExtendibleDataset open(hid_t parent, const std::string& name, hid_t type);
  // Appends `rows` rows from `data` (rows * product(row_dims) elements).
  void append(const void* data, hsize_t rows);
  // Drops every row from `rows` on.
  void truncate(hsize_t rows);
  hsize_t rows() const { return rows_; }

 private:
  Handle dataset_;
  hid_t type_ = -1;
  std::vector<hsize_t> row_dims_;
  hsize_t rows_ = 0;
  std::string name_;
};

void write_attribute(hid_t object, const std::string& name, const std::string& value);
void write_attribute(hid_t object, const std::string& name, double value);
void write_attribute(hid_t object, const std::string& name, std::int64_t value);

// Names of the links in a group (its members), in name order.
std::vector<std::string> member_names(hid_t group);
void remove_link(hid_t parent, const std::string& name);

bool has_attribute(hid_t object, const std::string& name);
std::string read_string_attribute(hid_t object, const std::string& name);
double read_double_attribute(hid_t object, const std::string& name);
std::int64_t read_int_attribute(hid_t object, const std::string& name);

// Whole dataset, with its shape.
template <class T>
std::vector<T> read_dataset(hid_t parent, const std::string& path, std::vector<hsize_t>* dims = nullptr);

}  // namespace talus::io::h5
