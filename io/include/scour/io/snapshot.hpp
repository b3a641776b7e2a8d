#pragma once
// Particle snapshots: HDF5 groups /snapshots/NNNNNN plus an XDMF index that ParaView opens
// (CONTRACT.md "Output directory"). Each snapshot opens, appends and closes the file, and the
// .xmf is rewritten atomically, so an interrupted run leaves readable output.
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace scour::io {

// An I/O failure; the app turns it into exit code 4.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One snapshot in the contract's layout: 3 components per vector, z = 0 in 2D.
struct Frame {
  double time = 0;
  std::vector<double> position;  // N×3
  std::vector<double> velocity;  // N×3
  std::vector<double> pressure;  // N
  std::vector<std::int8_t> kind; // N
  std::vector<std::int64_t> id;  // N
  std::size_t size() const { return pressure.size(); }
  void resize(std::size_t n);
};

class SnapshotWriter {
 public:
  // Creates DIR/particles.h5 and DIR/particles.xmf (replacing old ones).
  explicit SnapshotWriter(const std::filesystem::path& dir);
  // Reopens existing output for appending after `keep` snapshots (restart); later ones are dropped.
  SnapshotWriter(const std::filesystem::path& dir, std::size_t keep);
  void write(const Frame& f);
  std::size_t count() const { return entries_.size(); }

 private:
  struct Entry {
    double time;
    std::size_t n;
  };
  void write_frame(const Frame& f);
  void write_xdmf() const;
  std::filesystem::path dir_;
  std::vector<Entry> entries_;
  std::size_t connectivity_ = 0;  // length of /connectivity
};

// Reads one snapshot back (tests, restart checks).
Frame read_snapshot(const std::filesystem::path& h5, std::size_t index);
std::size_t snapshot_count(const std::filesystem::path& h5);

// Writes text to a temporary file and renames it over `path`.
void write_text_atomic(const std::filesystem::path& path, const std::string& text);

}  // namespace scour::io
