#include "scour/io/archive.hpp"

#include <hdf5.h>

#include <cstdio>
#include <unistd.h>

namespace scour::io {

namespace {

struct Handle {
  hid_t id;
  herr_t (*close)(hid_t);
  ~Handle() {
    if (id >= 0) close(id);
  }
};

void check(herr_t status, const std::filesystem::path& file, const std::string& what) {
  if (status < 0) throw IoError(file.string() + ": HDF5 " + what + " failed");
}

template <class T>
void write_1d(hid_t g, const std::string& name, hid_t file_type, hid_t mem_type, const T* data, std::size_t n,
              const std::filesystem::path& file) {
  const hsize_t dims[1] = {n};
  Handle space{H5Screate_simple(1, dims, nullptr), H5Sclose};
  Handle d{H5Dcreate2(g, name.c_str(), file_type, space.id, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose};
  if (space.id < 0 || d.id < 0) throw IoError(file.string() + ": HDF5 create " + name + " failed");
  if (n > 0) check(H5Dwrite(d.id, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), file, "write " + name);
}

template <class T>
std::vector<T> read_1d(hid_t g, const std::string& name, hid_t mem_type, const std::filesystem::path& file) {
  Handle d{H5Dopen2(g, name.c_str(), H5P_DEFAULT), H5Dclose};
  if (d.id < 0) throw IoError(file.string() + ": HDF5 open " + name + " failed");
  Handle space{H5Dget_space(d.id), H5Sclose};
  if (space.id < 0 || H5Sget_simple_extent_ndims(space.id) != 1)
    throw IoError(file.string() + ": " + name + " is not a 1-D dataset");
  hsize_t n = 0;
  H5Sget_simple_extent_dims(space.id, &n, nullptr);
  std::vector<T> v(static_cast<std::size_t>(n));
  if (n > 0) check(H5Dread(d.id, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), file, "read " + name);
  return v;
}

std::vector<std::string> names_in(hid_t g, const std::filesystem::path& file) {
  H5G_info_t info;
  check(H5Gget_info(g, &info), file, "group info");
  std::vector<std::string> out;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t len = H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (len < 0) throw IoError(file.string() + ": HDF5 link name failed");
    std::string s(static_cast<std::size_t>(len) + 1, '\0');
    H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, i, s.data(), s.size(), H5P_DEFAULT);
    s.resize(static_cast<std::size_t>(len));
    out.push_back(s);
  }
  return out;
}

}  // namespace

void write_archive(const std::filesystem::path& path, const Archive& a) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    Handle f{H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose};
    if (f.id < 0) throw IoError(tmp.string() + ": cannot create");
    Handle gf{H5Gcreate2(f.id, "/f64", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose};
    Handle gi{H5Gcreate2(f.id, "/i64", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose};
    Handle gt{H5Gcreate2(f.id, "/text", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose};
    if (gf.id < 0 || gi.id < 0 || gt.id < 0) throw IoError(tmp.string() + ": HDF5 create group failed");
    for (const auto& [k, v] : a.f64) write_1d(gf.id, k, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, v.data(), v.size(), tmp);
    for (const auto& [k, v] : a.i64) write_1d(gi.id, k, H5T_STD_I64LE, H5T_NATIVE_INT64, v.data(), v.size(), tmp);
    for (const auto& [k, v] : a.text) write_1d(gt.id, k, H5T_STD_U8LE, H5T_NATIVE_UCHAR, v.data(), v.size(), tmp);
    check(H5Fflush(f.id, H5F_SCOPE_GLOBAL), tmp, "flush");
  }
  // The data must be on disk before the rename makes it the checkpoint.
  if (std::FILE* fp = std::fopen(tmp.c_str(), "rb")) {
    ::fsync(fileno(fp));
    std::fclose(fp);
  }
  H5garbage_collect();  // HDF5's own free lists, as after a snapshot (snapshot.cpp)
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw IoError(path.string() + ": cannot replace (" + ec.message() + ")");
}

Archive read_archive(const std::filesystem::path& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  Handle f{H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose};
  if (f.id < 0) throw IoError(path.string() + ": cannot open as HDF5");
  Archive a;
  auto group = [&](const char* name) {
    if (H5Lexists(f.id, name, H5P_DEFAULT) <= 0) throw IoError(path.string() + ": not a scour checkpoint (no " + name + ")");
    return H5Gopen2(f.id, name, H5P_DEFAULT);
  };
  {
    Handle g{group("/f64"), H5Gclose};
    for (const auto& n : names_in(g.id, path)) a.f64[n] = read_1d<double>(g.id, n, H5T_NATIVE_DOUBLE, path);
  }
  {
    Handle g{group("/i64"), H5Gclose};
    for (const auto& n : names_in(g.id, path)) a.i64[n] = read_1d<std::int64_t>(g.id, n, H5T_NATIVE_INT64, path);
  }
  {
    Handle g{group("/text"), H5Gclose};
    for (const auto& n : names_in(g.id, path)) {
      const auto bytes = read_1d<unsigned char>(g.id, n, H5T_NATIVE_UCHAR, path);
      a.text[n] = std::string(bytes.begin(), bytes.end());
    }
  }
  return a;
}

}  // namespace scour::io
