// HDF5 trial files through the libhdf5 C API: one chunked, deflated dataset per field, contacts in CSR.
#include "host/dataset/trial_file.hpp"

#include <fcntl.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <type_traits>

#include "host/dataset/trial_fields.hpp"

namespace gk::host::dataset {
namespace {

namespace fs = std::filesystem;

// Root attribute "format" of every trial file.
constexpr const char* kFormat = "gripkit grasp trials";
constexpr unsigned kDeflateLevel = 4;
// Target size of one chunk; a chunk holds whole rows.
constexpr hsize_t kChunkBytes = 64 * 1024;

[[noreturn]] void fail(const fs::path& path, const std::string& what) {
  throw TrialFileError(path.string() + ": " + what);
}

// Owns one HDF5 identifier; close() reports the close's error, the destructor ignores it.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  ~Handle() { close(); }
  Handle(Handle&& other) noexcept : id_(other.id_), closer_(other.closer_) { other.id_ = -1; }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle& operator=(Handle&&) = delete;
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  bool close() {
    const bool ok = id_ < 0 || closer_(id_) >= 0;
    id_ = -1;
    return ok;
  }

 private:
  hid_t id_;
  Closer closer_;
};

// HDF5 prints its error stack by default; while this lives errors only come back as return codes.
class QuietErrors {
 public:
  QuietErrors() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietErrors() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }
  QuietErrors(const QuietErrors&) = delete;
  QuietErrors& operator=(const QuietErrors&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

// A field type as stored: scalars and std::array rows of one element type; bools as uint8, enums as their
// underlying integer.
template <class T>
struct Element {
  using type = T;
  static constexpr hsize_t width = 1;
};
template <class U, std::size_t K>
struct Element<std::array<U, K>> {
  using type = U;
  static constexpr hsize_t width = K;
};
template <class T>
struct StoredOf {
  using type = T;
};
template <class T>
requires std::is_enum_v<T>
struct StoredOf<T> {
  using type = std::underlying_type_t<T>;
};
template <>
struct StoredOf<bool> {
  using type = std::uint8_t;
};
template <class T>
using Stored = typename StoredOf<T>::type;

template <class T>
hid_t native_type() {
  if constexpr (std::is_same_v<T, std::uint8_t>) return H5T_NATIVE_UINT8;
  if constexpr (std::is_same_v<T, std::uint32_t>) return H5T_NATIVE_UINT32;
  if constexpr (std::is_same_v<T, std::uint64_t>) return H5T_NATIVE_UINT64;
  if constexpr (std::is_same_v<T, std::int32_t>) return H5T_NATIVE_INT32;
  if constexpr (std::is_same_v<T, std::int64_t>) return H5T_NATIVE_INT64;
  if constexpr (std::is_same_v<T, float>) return H5T_NATIVE_FLOAT;
  if constexpr (std::is_same_v<T, double>) return H5T_NATIVE_DOUBLE;
}

// Fixed-length, NUL-padded UTF-8 string type of `size` bytes.
Handle string_type(std::size_t size) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), size);
  H5Tset_strpad(type.get(), H5T_STR_NULLPAD);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  return type;
}

// File access without HDF5's flock: a trial file is never changed in place (written whole, then renamed),
// and cluster file systems that refuse flock (NFS, Lustre) would fail every open.
Handle file_access(const fs::path& path) {
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  if (!fapl.valid() || H5Pset_file_locking(fapl.get(), false, true) < 0)
    fail(path, "cannot set up the file access");
  return fapl;
}

// ---- writing ----

// Creates dataset `name` in `loc`, rows x width (1-D when width is 1), chunked + shuffled + deflated, and
// writes `data` (rows * width elements of `type`).
void write_dataset(const fs::path& path, hid_t loc, const std::string& name, hid_t type, hsize_t rows,
                   hsize_t width, const void* data) {
  const int rank = width == 1 ? 1 : 2;
  const hsize_t dims[2] = {rows, width};
  const hsize_t max_dims[2] = {H5S_UNLIMITED, width};
  const Handle space(H5Screate_simple(rank, dims, max_dims), H5Sclose);
  const Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  const hsize_t row_bytes = width * H5Tget_size(type);
  const hsize_t chunk[2] = {std::clamp<hsize_t>(kChunkBytes / row_bytes, 1, std::max<hsize_t>(rows, 1)),
                            width};
  if (!space.valid() || !dcpl.valid() || H5Pset_chunk(dcpl.get(), rank, chunk) < 0 ||
      H5Pset_shuffle(dcpl.get()) < 0 || H5Pset_deflate(dcpl.get(), kDeflateLevel) < 0)
    fail(path, "cannot set up dataset " + name);
  const Handle ds(H5Dcreate2(loc, name.c_str(), type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                  H5Dclose);
  if (!ds.valid()) fail(path, "cannot create dataset " + name);
  if (rows > 0 && H5Dwrite(ds.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    fail(path, "cannot write dataset " + name);
}

// Writes one column: get(row) of every row.
template <class Row, class Get>
void write_column(const fs::path& path, hid_t loc, const char* name, const std::vector<Row>& rows, Get get) {
  using Field = std::remove_cvref_t<decltype(get(std::declval<const Row&>()))>;
  const hsize_t n = rows.size();
  if constexpr (std::is_same_v<Field, std::string>) {
    std::size_t size = 1;
    for (const Row& r : rows) size = std::max(size, get(r).size());
    std::vector<char> buf(rows.size() * size, '\0');
    for (std::size_t i = 0; i < rows.size(); ++i)
      std::memcpy(&buf[i * size], get(rows[i]).data(), get(rows[i]).size());
    const Handle type = string_type(size);
    write_dataset(path, loc, name, type.get(), n, 1, buf.data());
  } else {
    using E = Element<Field>;
    using S = Stored<typename E::type>;
    std::vector<S> col;
    col.reserve(rows.size() * E::width);
    for (const Row& r : rows) {
      if constexpr (E::width == 1) {
        col.push_back(static_cast<S>(get(r)));
      } else {
        for (const auto v : get(r)) col.push_back(static_cast<S>(v));
      }
    }
    write_dataset(path, loc, name, native_type<S>(), n, E::width, col.data());
  }
}

void write_string_attribute(const fs::path& path, hid_t loc, const char* name, const std::string& value) {
  const Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  const Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  const Handle attr(H5Acreate2(loc, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  const char* text = value.c_str();
  if (!attr.valid() || H5Awrite(attr.get(), type.get(), &text) < 0)
    fail(path, std::string("cannot write attribute ") + name);
}

void write_int_attribute(const fs::path& path, hid_t loc, const char* name, std::int32_t value) {
  const Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  const Handle attr(H5Acreate2(loc, name, H5T_STD_I32LE, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!attr.valid() || H5Awrite(attr.get(), H5T_NATIVE_INT32, &value) < 0)
    fail(path, std::string("cannot write attribute ") + name);
}

Handle create_group(const fs::path& path, hid_t file, const char* name) {
  Handle group(H5Gcreate2(file, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
  if (!group.valid()) fail(path, std::string("cannot create group ") + name);
  return group;
}

void write_hdf5(const fs::path& path, const std::vector<TrialRecord>& trials, const std::string& generator) {
  const Handle fapl = file_access(path);
  Handle file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose);
  if (!file.valid()) fail(path, "cannot create the file");
  write_string_attribute(path, file.get(), "format", kFormat);
  write_int_attribute(path, file.get(), "schema_version", kTrialSchemaVersion);
  write_string_attribute(path, file.get(), "generator", generator);
  {
    const Handle group = create_group(path, file.get(), "/trials");
    visit_trial_fields(
        [&](const char* name, auto get) { write_column(path, group.get(), name, trials, get); });
    std::vector<std::uint64_t> offsets{0};
    std::vector<TrialContact> contacts;
    for (const TrialRecord& r : trials) {
      contacts.insert(contacts.end(), r.contacts.begin(), r.contacts.end());
      offsets.push_back(contacts.size());
    }
    write_dataset(path, group.get(), "contact_offset", H5T_NATIVE_UINT64, offsets.size(), 1, offsets.data());
    const Handle contact_group = create_group(path, file.get(), "/contacts");
    visit_contact_fields(
        [&](const char* name, auto get) { write_column(path, contact_group.get(), name, contacts, get); });
  }
  if (!file.close()) fail(path, "cannot close the file");
}

void fsync_path(const fs::path& path, int flags) {
  const int fd = ::open(path.c_str(), flags);
  if (fd < 0) fail(path, std::string("cannot open for fsync: ") + std::strerror(errno));
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) fail(path, std::string("fsync failed: ") + std::strerror(err));
}

// ---- reading ----

// Opens dataset `name` of `loc` and checks it is rows x width (1-D when width is 1).
Handle open_dataset(const fs::path& path, hid_t loc, const std::string& where, hsize_t rows, hsize_t width) {
  Handle ds(H5Dopen2(loc, where.c_str(), H5P_DEFAULT), H5Dclose);
  if (!ds.valid()) fail(path, "no dataset " + where);
  const Handle space(H5Dget_space(ds.get()), H5Sclose);
  const int rank = width == 1 ? 1 : 2;
  hsize_t dims[2] = {0, 0};
  if (H5Sget_simple_extent_ndims(space.get()) != rank ||
      H5Sget_simple_extent_dims(space.get(), dims, nullptr) < 0 || dims[0] != rows ||
      (rank == 2 && dims[1] != width))
    fail(path, "dataset " + where + " is not " + std::to_string(rows) +
                   (rank == 2 ? " x " + std::to_string(width) : ""));
  return ds;
}

void read_dataset(const fs::path& path, hid_t loc, const std::string& where, hid_t type, hsize_t rows,
                  hsize_t width, void* data) {
  const Handle ds = open_dataset(path, loc, where, rows, width);
  if (rows > 0 && H5Dread(ds.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    fail(path, "cannot read dataset " + where);
}

// Reads one column into get(row) of every row; `prefix` names the group in messages.
template <class Row, class Get>
void read_column(const fs::path& path, hid_t loc, const std::string& prefix, const char* name,
                 std::vector<Row>& rows, Get get) {
  using Field = std::remove_cvref_t<decltype(get(std::declval<Row&>()))>;
  const hsize_t n = rows.size();
  const std::string where = prefix + name;
  if constexpr (std::is_same_v<Field, std::string>) {
    const Handle ds = open_dataset(path, loc, where, n, 1);
    const Handle file_type(H5Dget_type(ds.get()), H5Tclose);
    if (H5Tget_class(file_type.get()) != H5T_STRING || H5Tis_variable_str(file_type.get()) != 0)
      fail(path, "dataset " + where + " is not a fixed-length string");
    const std::size_t size = H5Tget_size(file_type.get());
    const Handle type = string_type(size);
    std::vector<char> buf(rows.size() * size);
    if (n > 0 && H5Dread(ds.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) < 0)
      fail(path, "cannot read dataset " + where);
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const char* s = &buf[i * size];
      get(rows[i]).assign(s, static_cast<std::size_t>(std::find(s, s + size, '\0') - s));
    }
  } else {
    using E = Element<Field>;
    using U = typename E::type;
    using S = Stored<U>;
    std::vector<S> col(rows.size() * E::width);
    read_dataset(path, loc, where, native_type<S>(), n, E::width, col.data());
    for (std::size_t i = 0; i < rows.size(); ++i) {
      if constexpr (E::width == 1) {
        get(rows[i]) = static_cast<U>(col[i]);
      } else {
        for (std::size_t k = 0; k < E::width; ++k) get(rows[i])[k] = static_cast<U>(col[i * E::width + k]);
      }
    }
  }
}

Handle open_attribute(const fs::path& path, hid_t loc, const char* name, const char* missing) {
  if (H5Aexists(loc, name) <= 0) fail(path, missing);
  Handle attr(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose);
  if (!attr.valid()) fail(path, std::string("cannot open attribute ") + name);
  return attr;
}

std::string read_string_attribute(const fs::path& path, hid_t loc, const char* name, const char* missing) {
  const Handle attr = open_attribute(path, loc, name, missing);
  const Handle file_type(H5Aget_type(attr.get()), H5Tclose);
  if (H5Tget_class(file_type.get()) != H5T_STRING)
    fail(path, std::string("attribute ") + name + " is not a string");
  if (H5Tis_variable_str(file_type.get()) > 0) {
    const Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(type.get(), H5T_VARIABLE);
    H5Tset_cset(type.get(), H5Tget_cset(file_type.get()));
    char* text = nullptr;
    if (H5Aread(attr.get(), type.get(), &text) < 0) fail(path, std::string("cannot read attribute ") + name);
    std::string value = text ? text : "";
    H5free_memory(text);
    return value;
  }
  const std::size_t size = H5Tget_size(file_type.get());
  std::string value(size, '\0');
  const Handle type = string_type(size);
  if (H5Aread(attr.get(), type.get(), value.data()) < 0)
    fail(path, std::string("cannot read attribute ") + name);
  value.resize(std::strlen(value.c_str()));
  return value;
}

std::int32_t read_int_attribute(const fs::path& path, hid_t loc, const char* name, const char* missing) {
  const Handle attr = open_attribute(path, loc, name, missing);
  std::int32_t value = 0;
  if (H5Aread(attr.get(), H5T_NATIVE_INT32, &value) < 0)
    fail(path, std::string("cannot read attribute ") + name);
  return value;
}

Handle open_group(const fs::path& path, hid_t file, const char* name) {
  Handle group(H5Gopen2(file, name, H5P_DEFAULT), H5Gclose);
  if (!group.valid()) fail(path, std::string("no group ") + name);
  return group;
}

// Bytes of one row of a table as stored uncompressed (a string column counts one byte).
template <class Row, class Visitor>
hsize_t raw_row_bytes(Visitor visit_fields) {
  hsize_t bytes = 0;
  visit_fields([&](const char*, auto get) {
    using Field = std::remove_cvref_t<decltype(get(std::declval<Row&>()))>;
    if constexpr (std::is_same_v<Field, std::string>) {
      bytes += 1;
    } else {
      bytes += Element<Field>::width * sizeof(Stored<typename Element<Field>::type>);
    }
  });
  return bytes;
}

// Refuses a row count whose uncompressed data could not come from a file of this size (deflate expands at
// most about 1032 times), before anything is allocated for it.
void check_rows_fit(const fs::path& path, const char* table, hsize_t rows, hsize_t row_bytes) {
  constexpr hsize_t kMaxInflation = 1100;
  constexpr hsize_t kSlackBytes = 1 << 20;
  std::error_code ec;
  const hsize_t file_bytes = fs::file_size(path, ec);
  if (ec) fail(path, "cannot stat the file: " + ec.message());
  if (rows > (kMaxInflation * file_bytes + kSlackBytes) / row_bytes)
    fail(path, std::string(table) + " claims " + std::to_string(rows) + " rows, more than the file can hold");
}

hsize_t row_count(const fs::path& path, hid_t group) {
  const Handle ds(H5Dopen2(group, "key", H5P_DEFAULT), H5Dclose);
  if (!ds.valid()) fail(path, "no dataset /trials/key");
  const Handle space(H5Dget_space(ds.get()), H5Sclose);
  hsize_t dims[1] = {0};
  if (H5Sget_simple_extent_ndims(space.get()) != 1 ||
      H5Sget_simple_extent_dims(space.get(), dims, nullptr) < 0)
    fail(path, "dataset /trials/key is not 1-D");
  return dims[0];
}

void check_record(const fs::path& path, const TrialRecord& r) {
  if (static_cast<unsigned>(r.effector) > static_cast<unsigned>(Effector::kHand))
    fail(path, "trial " + describe_trial(r) + ": effector out of range");
  if (static_cast<unsigned>(r.source) > static_cast<unsigned>(HypothesisSource::kStrategy2d))
    fail(path, "trial " + describe_trial(r) + ": source out of range");
}

TrialFile read_hdf5(const fs::path& path) {
  const Handle fapl = file_access(path);
  const Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get()), H5Fclose);
  if (!file.valid()) fail(path, "cannot open the HDF5 file");
  if (read_string_attribute(path, file.get(), "format", "not a gripkit trial file (no format attribute)") !=
      kFormat)
    fail(path, "not a gripkit trial file (format attribute differs)");
  TrialFile out;
  out.schema_version = read_int_attribute(path, file.get(), "schema_version", "no schema_version attribute");
  if (out.schema_version != kTrialSchemaVersion)
    fail(path, "trial schema version " + std::to_string(out.schema_version) +
                   ", this gripkit reads version " + std::to_string(kTrialSchemaVersion));
  out.generator = read_string_attribute(path, file.get(), "generator", "no generator attribute");
  const Handle group = open_group(path, file.get(), "/trials");
  const hsize_t n = row_count(path, group.get());
  check_rows_fit(path, "/trials", n, raw_row_bytes<TrialRecord>([](auto&& v) { visit_trial_fields(v); }));
  out.trials.resize(n);
  visit_trial_fields(
      [&](const char* name, auto get) { read_column(path, group.get(), "/trials/", name, out.trials, get); });
  std::vector<std::uint64_t> offsets(n + 1);
  read_dataset(path, group.get(), "contact_offset", H5T_NATIVE_UINT64, n + 1, 1, offsets.data());
  if (offsets[0] != 0 || !std::is_sorted(offsets.begin(), offsets.end()))
    fail(path, "dataset /trials/contact_offset does not start at 0 and rise");
  const Handle contact_group = open_group(path, file.get(), "/contacts");
  check_rows_fit(path, "/contacts", offsets[n],
                 raw_row_bytes<TrialContact>([](auto&& v) { visit_contact_fields(v); }));
  std::vector<TrialContact> contacts(offsets[n]);
  visit_contact_fields([&](const char* name, auto get) {
    read_column(path, contact_group.get(), "/contacts/", name, contacts, get);
  });
  for (std::size_t i = 0; i < n; ++i) {
    TrialRecord& r = out.trials[i];
    check_record(path, r);
    r.contacts.assign(contacts.begin() + static_cast<std::ptrdiff_t>(offsets[i]),
                      contacts.begin() + static_cast<std::ptrdiff_t>(offsets[i + 1]));
  }
  return out;
}

}  // namespace

void write_trial_file(const fs::path& path, const std::vector<TrialRecord>& trials,
                      const std::string& generator) {
  const QuietErrors quiet;
  fs::path tmp = path;
  tmp += ".tmp";
  try {
    write_hdf5(tmp, trials, generator);
    fsync_path(tmp, O_RDONLY);
  } catch (...) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw;
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) fail(path, "cannot rename " + tmp.string() + ": " + ec.message());
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  fsync_path(dir, O_RDONLY | O_DIRECTORY);
}

TrialFile read_trial_file(const fs::path& path) {
  const QuietErrors quiet;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) fail(path, "no such file");
  if (H5Fis_hdf5(path.c_str()) <= 0) fail(path, "not an HDF5 file");
  return read_hdf5(path);
}

}  // namespace gk::host::dataset
