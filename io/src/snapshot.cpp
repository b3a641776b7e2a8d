#include "scour/io/snapshot.hpp"

#include <hdf5.h>

#include <cstdio>
#include <fstream>
#include <numeric>
#include <sstream>

namespace scour::io {

namespace {

std::string group_name(std::size_t i) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "/snapshots/%06zu", i);
  return buf;
}

void check(herr_t status, const std::string& what) {
  if (status < 0) throw IoError("HDF5: " + what + " failed");
}
hid_t checked(hid_t id, const std::string& what) {
  if (id < 0) throw IoError("HDF5: " + what + " failed");
  return id;
}

// Closes an HDF5 handle when leaving scope.
struct Handle {
  hid_t id;
  herr_t (*close)(hid_t);
  ~Handle() {
    if (id >= 0) close(id);
  }
};

template <class T>
void write_dataset(hid_t g, const char* name, hid_t file_type, hid_t mem_type, const T* data,
                   std::size_t rows, std::size_t cols) {
  hsize_t dims[2] = {rows, cols};
  Handle space{checked(H5Screate_simple(cols == 1 ? 1 : 2, dims, nullptr), "dataspace"), H5Sclose};
  Handle d{checked(H5Dcreate2(g, name, file_type, space.id, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                   std::string("create dataset ") + name),
           H5Dclose};
  if (rows > 0) check(H5Dwrite(d.id, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), name);
}

template <class T>
std::vector<T> read_dataset(hid_t g, const char* name, hid_t mem_type, std::size_t per_row) {
  Handle d{checked(H5Dopen2(g, name, H5P_DEFAULT), std::string("open ") + name), H5Dclose};
  Handle space{H5Dget_space(d.id), H5Sclose};
  hsize_t dims[2] = {0, 0};
  H5Sget_simple_extent_dims(space.id, dims, nullptr);
  std::vector<T> v(static_cast<std::size_t>(dims[0]) * per_row);
  if (!v.empty()) check(H5Dread(d.id, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), name);
  return v;
}

hid_t open_file(const std::filesystem::path& p, unsigned mode) {
  // Quiet the default HDF5 error stack: failures become IoError messages.
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  return H5Fopen(p.c_str(), mode, H5P_DEFAULT);
}

}  // namespace

void Frame::resize(std::size_t n) {
  position.resize(3 * n);
  velocity.resize(3 * n);
  pressure.resize(n);
  kind.resize(n);
  id.resize(n);
}

void write_text_atomic(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw IoError(tmp.string() + ": cannot open for writing");
    f << text;
    f.flush();
    if (!f) throw IoError(tmp.string() + ": write failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw IoError(path.string() + ": cannot replace (" + ec.message() + ")");
}

SnapshotWriter::SnapshotWriter(const std::filesystem::path& dir) : dir_(dir) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const auto h5 = dir_ / "particles.h5";
  Handle f{H5Fcreate(h5.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose};
  if (f.id < 0) throw IoError(h5.string() + ": cannot create");
  Handle g{checked(H5Gcreate2(f.id, "/snapshots", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "create /snapshots"), H5Gclose};
  write_xdmf();
}

SnapshotWriter::SnapshotWriter(const std::filesystem::path& dir, std::size_t keep) : dir_(dir) {
  const auto h5 = dir_ / "particles.h5";
  Handle f{open_file(h5, H5F_ACC_RDWR), H5Fclose};
  if (f.id < 0) throw IoError(h5.string() + ": cannot open for appending");
  const std::size_t have = snapshot_count(h5);
  if (have < keep)
    throw IoError(h5.string() + ": has " + std::to_string(have) + " snapshots, the checkpoint expects " +
                  std::to_string(keep));
  for (std::size_t i = 0; i < have; ++i) {
    const std::string name = group_name(i);
    if (i >= keep) {
      check(H5Ldelete(f.id, name.c_str(), H5P_DEFAULT), "delete " + name);
      continue;
    }
    Handle g{checked(H5Gopen2(f.id, name.c_str(), H5P_DEFAULT), name), H5Gclose};
    Handle a{checked(H5Aopen(g.id, "time", H5P_DEFAULT), name + "/time"), H5Aclose};
    double t = 0;
    check(H5Aread(a.id, H5T_NATIVE_DOUBLE, &t), name + "/time");
    Handle d{checked(H5Dopen2(g.id, "pressure", H5P_DEFAULT), name + "/pressure"), H5Dclose};
    Handle s{H5Dget_space(d.id), H5Sclose};
    hsize_t n = 0;
    H5Sget_simple_extent_dims(s.id, &n, nullptr);
    entries_.push_back({t, static_cast<std::size_t>(n)});
  }
  if (H5Lexists(f.id, "/connectivity", H5P_DEFAULT) > 0) {
    Handle d{H5Dopen2(f.id, "/connectivity", H5P_DEFAULT), H5Dclose};
    Handle s{H5Dget_space(d.id), H5Sclose};
    hsize_t n = 0;
    H5Sget_simple_extent_dims(s.id, &n, nullptr);
    connectivity_ = static_cast<std::size_t>(n);
  }
  write_xdmf();
}

void SnapshotWriter::write(const Frame& fr) {
  write_frame(fr);
  // HDF5 keeps the blocks it freed on free lists of their own, one per block size. Snapshots
  // of an open case have a new particle count each time, so those lists grew with the run
  // (heaptrack, seawall 10 mm: +215 kB of live heap from 0.6 to 2.0 s); returned here.
  H5garbage_collect();
}

void SnapshotWriter::write_frame(const Frame& fr) {
  const auto h5 = dir_ / "particles.h5";
  Handle f{open_file(h5, H5F_ACC_RDWR), H5Fclose};
  if (f.id < 0) throw IoError(h5.string() + ": cannot open for writing");
  const std::size_t n = fr.size();
  const std::string name = group_name(entries_.size());
  {
    Handle g{checked(H5Gcreate2(f.id, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "create " + name), H5Gclose};
    Handle space{H5Screate(H5S_SCALAR), H5Sclose};
    Handle a{checked(H5Acreate2(g.id, "time", H5T_IEEE_F64LE, space.id, H5P_DEFAULT, H5P_DEFAULT), "time"), H5Aclose};
    check(H5Awrite(a.id, H5T_NATIVE_DOUBLE, &fr.time), "time");
    write_dataset(g.id, "position", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, fr.position.data(), n, 3);
    write_dataset(g.id, "velocity", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, fr.velocity.data(), n, 3);
    write_dataset(g.id, "pressure", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, fr.pressure.data(), n, 1);
    write_dataset(g.id, "kind", H5T_STD_I8LE, H5T_NATIVE_INT8, fr.kind.data(), n, 1);
    write_dataset(g.id, "id", H5T_STD_I64LE, H5T_NATIVE_INT64, fr.id.data(), n, 1);
  }
  // ParaView's Polyvertex topology needs an explicit connectivity: one shared 0..N-1 index
  // array that each snapshot selects a prefix of (a HyperSlab), grown when N grows.
  if (n > connectivity_) {
    if (H5Lexists(f.id, "/connectivity", H5P_DEFAULT) > 0)
      check(H5Ldelete(f.id, "/connectivity", H5P_DEFAULT), "delete /connectivity");
    const std::size_t len = n + n / 4 + 16;
    std::vector<std::int64_t> idx(len);
    std::iota(idx.begin(), idx.end(), std::int64_t{0});
    write_dataset(f.id, "/connectivity", H5T_STD_I64LE, H5T_NATIVE_INT64, idx.data(), len, 1);
    connectivity_ = len;
  }
  check(H5Fflush(f.id, H5F_SCOPE_GLOBAL), "flush");
  entries_.push_back({fr.time, n});
  write_xdmf();
}

void SnapshotWriter::write_xdmf() const {
  std::ostringstream x;
  x.precision(17);
  x << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
    << "  <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    const std::size_t n = entries_[i].n;
    const std::string g = "particles.h5:" + group_name(i);
    auto item = [&](const char* ds, const char* type, int prec, bool vec) {
      x << "     <DataItem Dimensions=\"" << n << (vec ? " 3" : "") << "\" NumberType=\"" << type
        << "\" Precision=\"" << prec << "\" Format=\"HDF\">" << g << "/" << ds << "</DataItem>\n";
    };
    x << "   <Grid Name=\"" << group_name(i).substr(11) << "\" GridType=\"Uniform\">\n"
      << "    <Time Value=\"" << entries_[i].time << "\"/>\n"
      << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\" NodesPerElement=\"1\">\n"
      << "     <DataItem ItemType=\"HyperSlab\" Dimensions=\"" << n << "\" Type=\"HyperSlab\">\n"
      << "      <DataItem Dimensions=\"3 1\" Format=\"XML\">0 1 " << n << "</DataItem>\n"
      << "      <DataItem Dimensions=\"" << connectivity_
      << "\" NumberType=\"Int\" Precision=\"8\" Format=\"HDF\">particles.h5:/connectivity</DataItem>\n"
      << "     </DataItem>\n    </Topology>\n"
      << "    <Geometry GeometryType=\"XYZ\">\n";
    item("position", "Float", 8, true);
    x << "    </Geometry>\n    <Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">\n";
    item("velocity", "Float", 8, true);
    x << "    </Attribute>\n    <Attribute Name=\"pressure\" AttributeType=\"Scalar\" Center=\"Node\">\n";
    item("pressure", "Float", 8, false);
    x << "    </Attribute>\n    <Attribute Name=\"kind\" AttributeType=\"Scalar\" Center=\"Node\">\n";
    item("kind", "Char", 1, false);
    x << "    </Attribute>\n    <Attribute Name=\"id\" AttributeType=\"Scalar\" Center=\"Node\">\n";
    item("id", "Int", 8, false);
    x << "    </Attribute>\n   </Grid>\n";
  }
  x << "  </Grid>\n </Domain>\n</Xdmf>\n";
  write_text_atomic(dir_ / "particles.xmf", x.str());
}

std::size_t snapshot_count(const std::filesystem::path& h5) {
  Handle f{open_file(h5, H5F_ACC_RDONLY), H5Fclose};
  if (f.id < 0) throw IoError(h5.string() + ": cannot open");
  Handle g{checked(H5Gopen2(f.id, "/snapshots", H5P_DEFAULT), "open /snapshots"), H5Gclose};
  H5G_info_t info;
  check(H5Gget_info(g.id, &info), "group info");
  return static_cast<std::size_t>(info.nlinks);
}

Frame read_snapshot(const std::filesystem::path& h5, std::size_t index) {
  Handle f{open_file(h5, H5F_ACC_RDONLY), H5Fclose};
  if (f.id < 0) throw IoError(h5.string() + ": cannot open");
  const std::string name = group_name(index);
  Handle g{checked(H5Gopen2(f.id, name.c_str(), H5P_DEFAULT), "open " + name), H5Gclose};
  Frame fr;
  Handle a{checked(H5Aopen(g.id, "time", H5P_DEFAULT), "time"), H5Aclose};
  check(H5Aread(a.id, H5T_NATIVE_DOUBLE, &fr.time), "time");
  fr.position = read_dataset<double>(g.id, "position", H5T_NATIVE_DOUBLE, 3);
  fr.velocity = read_dataset<double>(g.id, "velocity", H5T_NATIVE_DOUBLE, 3);
  fr.pressure = read_dataset<double>(g.id, "pressure", H5T_NATIVE_DOUBLE, 1);
  fr.kind = read_dataset<std::int8_t>(g.id, "kind", H5T_NATIVE_INT8, 1);
  fr.id = read_dataset<std::int64_t>(g.id, "id", H5T_NATIVE_INT64, 1);
  return fr;
}

}  // namespace scour::io
