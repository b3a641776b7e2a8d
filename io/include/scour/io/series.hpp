#pragma once
// series.csv (one header row, one row per series interval) and summary.json.
#include "scour/io/snapshot.hpp"

#include <cstdio>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace scour::io {

class SeriesWriter {
 public:
  SeriesWriter(const std::filesystem::path& file, std::vector<std::string> columns);
  // Reopens for appending (restart), keeping the header and the first `keep_rows` rows; the
  // header must name the same columns. Throws IoError when the file has fewer rows.
  SeriesWriter(const std::filesystem::path& file, std::vector<std::string> columns, std::size_t keep_rows);
  ~SeriesWriter();
  SeriesWriter(const SeriesWriter&) = delete;
  SeriesWriter& operator=(const SeriesWriter&) = delete;
  // One value per column, in column order (the first column is time).
  void row(std::span<const double> values);
  const std::vector<std::string>& columns() const { return columns_; }
  // Data rows in the file (kept ones included).
  std::size_t rows() const { return rows_; }

 private:
  std::FILE* f_ = nullptr;
  std::filesystem::path path_;
  std::vector<std::string> columns_;
  std::size_t rows_ = 0;
};

// A CSV file as written by SeriesWriter: the header's column names and every data row as
// numbers. Throws IoError when it cannot be read, a row has another number of fields than
// the header, or a field is not a number.
struct Table {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  // Index of a column, -1 if there is none of that name.
  int column(const std::string& name) const;
};
Table read_table(const std::filesystem::path& file);

// A JSON object built key by key, keys in insertion order; values are serialised on insert.
class JsonObject {
 public:
  JsonObject& set(const std::string& key, double v);
  JsonObject& set(const std::string& key, long v);
  JsonObject& set(const std::string& key, int v) { return set(key, static_cast<long>(v)); }
  JsonObject& set(const std::string& key, std::size_t v) { return set(key, static_cast<long>(v)); }
  JsonObject& set(const std::string& key, bool v);
  JsonObject& set(const std::string& key, const std::string& v);
  JsonObject& set(const std::string& key, const char* v) { return set(key, std::string(v)); }
  JsonObject& set(const std::string& key, const std::vector<std::string>& v);
  JsonObject& set(const std::string& key, const JsonObject& v);
  std::string dump(int indent = 0) const;

 private:
  std::vector<std::pair<std::string, std::string>> items_;
  std::vector<bool> nested_;
};

std::string json_escape(const std::string& s);

}  // namespace scour::io
