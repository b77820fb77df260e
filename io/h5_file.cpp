#include "io/h5_file.hpp"

#include <numeric>
#include <utility>

namespace talus::io::h5 {

namespace {

// HDF5 prints its own error stack by default; talus reports through
// exceptions. Its exit handler is left out too: talus closes every file it
// opens, and after a close that failed (a full disk) HDF5 1.10's handler
// crashes on the half-closed file at exit. H5dont_atexit must come before
// any other HDF5 call.
struct SilenceHdf5 {
  SilenceHdf5() {
    H5dont_atexit();
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
};
const SilenceHdf5 silence_hdf5;

hid_t check(hid_t id, const std::string& what) {
  if (id < 0) throw H5Error("HDF5: cannot " + what);
  return id;
}
void check_status(herr_t status, const std::string& what) {
  if (status < 0) throw H5Error("HDF5: cannot " + what);
}

hsize_t product(const std::vector<hsize_t>& dims) {
  return std::accumulate(dims.begin(), dims.end(), hsize_t{1}, [](hsize_t a, hsize_t b) { return a * b; });
}

}  // namespace

Handle::Handle(hid_t id, Closer closer, const std::string& what) : id_(check(id, what)), closer_(closer) {}
Handle::Handle(Handle&& other) noexcept : id_(std::exchange(other.id_, -1)), closer_(other.closer_) {}
Handle& Handle::operator=(Handle&& other) noexcept {
  if (this != &other) {
    close();
    id_ = std::exchange(other.id_, -1);
    closer_ = other.closer_;
  }
  return *this;
}
Handle::~Handle() { close(); }
void Handle::close() {
  if (id_ >= 0 && closer_) closer_(id_);
  id_ = -1;
}

// Files in the HDF5 1.8 format or later, where an attribute may exceed
// 64 KiB (dense attribute storage): the run's scene text does, with a mesh
// wall of many triangles.
namespace {
Handle file_access() {
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "make file access properties");
  check_status(H5Pset_libver_bounds(fapl.id(), H5F_LIBVER_V18, H5F_LIBVER_LATEST), "set the file format bounds");
  return fapl;
}
}  // namespace

Handle create_file(const std::string& path) {
  const Handle fapl = file_access();
  return Handle(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.id()), H5Fclose, "create " + path);
}
Handle open_file(const std::string& path, bool writable) {
  const Handle fapl = file_access();
  return Handle(H5Fopen(path.c_str(), writable ? H5F_ACC_RDWR : H5F_ACC_RDONLY, fapl.id()), H5Fclose,
                "open " + path + " (is it an HDF5 file?)");
}
Handle create_group(hid_t parent, const std::string& name) {
  return Handle(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose,
                "create group " + name);
}
Handle open_group(hid_t parent, const std::string& name) {
  return Handle(H5Gopen2(parent, name.c_str(), H5P_DEFAULT), H5Gclose, "open group " + name);
}
bool exists(hid_t parent, const std::string& path) {
  // Each link along the path must exist before the next is asked for.
  std::size_t start = 0;
  while (true) {
    const std::size_t slash = path.find('/', start + 1);
    const std::string prefix = path.substr(0, slash);
    if (!prefix.empty() && prefix != "/" && H5Lexists(parent, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    if (slash == std::string::npos) return true;
    start = slash;
  }
}

template <class T>
void write_dataset(hid_t parent, const std::string& name, const std::vector<hsize_t>& dims, const std::vector<T>& data) {
  if (product(dims) != data.size()) throw H5Error("HDF5: dataset " + name + " has the wrong number of elements");
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose,
               "make the space of " + name);
  Handle set(H5Dcreate2(parent, name.c_str(), native_type<T>(), space.id(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
             H5Dclose, "create dataset " + name);
  if (!data.empty())
    check_status(H5Dwrite(set.id(), native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()), "write " + name);
}
template void write_dataset<double>(hid_t, const std::string&, const std::vector<hsize_t>&, const std::vector<double>&);
template void write_dataset<std::int64_t>(hid_t, const std::string&, const std::vector<hsize_t>&,
                                          const std::vector<std::int64_t>&);
template void write_dataset<std::int32_t>(hid_t, const std::string&, const std::vector<hsize_t>&,
                                          const std::vector<std::int32_t>&);

ExtendibleDataset::ExtendibleDataset(hid_t parent, const std::string& name, hid_t type, std::vector<hsize_t> row_dims,
                                     hsize_t rows_per_chunk)
    : type_(type), row_dims_(std::move(row_dims)), name_(name) {
  std::vector<hsize_t> dims{0}, max_dims{H5S_UNLIMITED}, chunk{rows_per_chunk > 0 ? rows_per_chunk : 1};
  for (hsize_t d : row_dims_) {
    dims.push_back(d);
    max_dims.push_back(d);
    chunk.push_back(d > 0 ? d : 1);
  }
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), max_dims.data()), H5Sclose,
               "make the space of " + name);
  Handle properties(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, "make properties of " + name);
  check_status(H5Pset_chunk(properties.id(), static_cast<int>(chunk.size()), chunk.data()), "chunk " + name);
  dataset_ = Handle(H5Dcreate2(parent, name.c_str(), type, space.id(), H5P_DEFAULT, properties.id(), H5P_DEFAULT),
                    H5Dclose, "create dataset " + name);
}

void ExtendibleDataset::append(const void* data, hsize_t rows) {
  if (rows == 0) return;
  std::vector<hsize_t> new_dims{rows_ + rows}, start{rows_}, count{rows};
  for (hsize_t d : row_dims_) {
    new_dims.push_back(d);
    start.push_back(0);
    count.push_back(d);
  }
  check_status(H5Dset_extent(dataset_.id(), new_dims.data()), "extend " + name_);
  Handle file_space(H5Dget_space(dataset_.id()), H5Sclose, "get the space of " + name_);
  check_status(H5Sselect_hyperslab(file_space.id(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr),
               "select rows of " + name_);
  Handle memory_space(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr), H5Sclose,
                      "make a memory space for " + name_);
  check_status(H5Dwrite(dataset_.id(), type_, memory_space.id(), file_space.id(), H5P_DEFAULT, data),
               "append to " + name_);
  rows_ += rows;
}

ExtendibleDataset ExtendibleDataset::open(hid_t parent, const std::string& name, hid_t type) {
  ExtendibleDataset d;
  d.name_ = name;
  d.type_ = type;
  d.dataset_ = Handle(H5Dopen2(parent, name.c_str(), H5P_DEFAULT), H5Dclose, "open dataset " + name);
  Handle space(H5Dget_space(d.dataset_.id()), H5Sclose, "get the space of " + name);
  const int rank = H5Sget_simple_extent_ndims(space.id());
  if (rank < 1) throw H5Error("HDF5: dataset " + name + " is not extendible");
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space.id(), dims.data(), nullptr);
  d.rows_ = dims[0];
  d.row_dims_.assign(dims.begin() + 1, dims.end());
  return d;
}

void ExtendibleDataset::truncate(hsize_t rows) {
  if (rows >= rows_) return;
  std::vector<hsize_t> new_dims{rows};
  new_dims.insert(new_dims.end(), row_dims_.begin(), row_dims_.end());
  check_status(H5Dset_extent(dataset_.id(), new_dims.data()), "truncate " + name_);
  rows_ = rows;
}

std::vector<std::string> member_names(hid_t group) {
  H5G_info_t info;
  check_status(H5Gget_info(group, &info), "list a group");
  std::vector<std::string> names;
  for (hsize_t k = 0; k < info.nlinks; ++k) {
    const ssize_t size = H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, k, nullptr, 0, H5P_DEFAULT);
    if (size < 0) throw H5Error("HDF5: cannot name a group member");
    std::string name(static_cast<std::size_t>(size) + 1, '\0');
    H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, k, name.data(), name.size(), H5P_DEFAULT);
    name.resize(static_cast<std::size_t>(size));
    names.push_back(name);
  }
  return names;
}

void remove_link(hid_t parent, const std::string& name) {
  check_status(H5Ldelete(parent, name.c_str(), H5P_DEFAULT), "remove " + name);
}

namespace {

void replace_attribute(hid_t object, const std::string& name) {
  if (H5Aexists(object, name.c_str()) > 0) check_status(H5Adelete(object, name.c_str()), "replace attribute " + name);
}

template <class T>
void write_scalar_attribute(hid_t object, const std::string& name, T value) {
  replace_attribute(object, name);
  Handle space(H5Screate(H5S_SCALAR), H5Sclose, "make a scalar space");
  Handle attribute(H5Acreate2(object, name.c_str(), native_type<T>(), space.id(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
                   "create attribute " + name);
  check_status(H5Awrite(attribute.id(), native_type<T>(), &value), "write attribute " + name);
}

template <class T>
T read_scalar_attribute(hid_t object, const std::string& name) {
  Handle attribute(H5Aopen(object, name.c_str(), H5P_DEFAULT), H5Aclose, "open attribute " + name);
  T value{};
  check_status(H5Aread(attribute.id(), native_type<T>(), &value), "read attribute " + name);
  return value;
}

}  // namespace

void write_attribute(hid_t object, const std::string& name, const std::string& value) {
  replace_attribute(object, name);
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose, "copy the string type");
  check_status(H5Tset_size(type.id(), value.empty() ? 1 : value.size()), "size a string type");
  check_status(H5Tset_strpad(type.id(), H5T_STR_NULLPAD), "pad a string type");
  Handle space(H5Screate(H5S_SCALAR), H5Sclose, "make a scalar space");
  Handle attribute(H5Acreate2(object, name.c_str(), type.id(), space.id(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
                   "create attribute " + name);
  const std::string padded = value.empty() ? std::string(1, '\0') : value;
  check_status(H5Awrite(attribute.id(), type.id(), padded.data()), "write attribute " + name);
}
void write_attribute(hid_t object, const std::string& name, double value) { write_scalar_attribute(object, name, value); }
void write_attribute(hid_t object, const std::string& name, std::int64_t value) {
  write_scalar_attribute(object, name, value);
}

bool has_attribute(hid_t object, const std::string& name) { return H5Aexists(object, name.c_str()) > 0; }

std::string read_string_attribute(hid_t object, const std::string& name) {
  Handle attribute(H5Aopen(object, name.c_str(), H5P_DEFAULT), H5Aclose, "open attribute " + name);
  Handle type(H5Aget_type(attribute.id()), H5Tclose, "get the type of " + name);
  const std::size_t size = H5Tget_size(type.id());
  std::string value(size, '\0');
  check_status(H5Aread(attribute.id(), type.id(), value.data()), "read attribute " + name);
  value.resize(value.find_last_not_of('\0') + 1);
  return value;
}
double read_double_attribute(hid_t object, const std::string& name) { return read_scalar_attribute<double>(object, name); }
std::int64_t read_int_attribute(hid_t object, const std::string& name) {
  return read_scalar_attribute<std::int64_t>(object, name);
}

template <class T>
std::vector<T> read_dataset(hid_t parent, const std::string& path, std::vector<hsize_t>* dims) {
  Handle set(H5Dopen2(parent, path.c_str(), H5P_DEFAULT), H5Dclose, "open dataset " + path);
  Handle space(H5Dget_space(set.id()), H5Sclose, "get the space of " + path);
  const int rank = H5Sget_simple_extent_ndims(space.id());
  std::vector<hsize_t> shape(static_cast<std::size_t>(rank > 0 ? rank : 0));
  if (rank > 0) H5Sget_simple_extent_dims(space.id(), shape.data(), nullptr);
  std::vector<T> data(product(shape));
  if (!data.empty())
    check_status(H5Dread(set.id(), native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()), "read " + path);
  if (dims) *dims = shape;
  return data;
}
template std::vector<double> read_dataset<double>(hid_t, const std::string&, std::vector<hsize_t>*);
template std::vector<std::int64_t> read_dataset<std::int64_t>(hid_t, const std::string&, std::vector<hsize_t>*);
template std::vector<std::int32_t> read_dataset<std::int32_t>(hid_t, const std::string&, std::vector<hsize_t>*);

}  // namespace talus::io::h5
