#include "scour/io/series.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace scour::io {

SeriesWriter::SeriesWriter(const std::filesystem::path& file, std::vector<std::string> columns)
    : path_(file), columns_(std::move(columns)) {
  f_ = std::fopen(file.c_str(), "w");
  if (!f_) throw IoError(file.string() + ": cannot create");
  for (std::size_t i = 0; i < columns_.size(); ++i)
    std::fprintf(f_, "%s%s", i ? "," : "", columns_[i].c_str());
  std::fprintf(f_, "\n");
  std::fflush(f_);
}

SeriesWriter::SeriesWriter(const std::filesystem::path& file, std::vector<std::string> columns,
                           std::size_t keep_rows)
    : path_(file), columns_(std::move(columns)) {
  std::ifstream in(file);
  if (!in) throw IoError(file.string() + ": cannot open for appending");
  std::string header, line, kept;
  std::getline(in, header);
  std::string want;
  for (std::size_t i = 0; i < columns_.size(); ++i) want += (i ? "," : "") + columns_[i];
  if (header != want) throw IoError(file.string() + ": header does not match the case's columns");
  while (rows_ < keep_rows && std::getline(in, line)) {
    if (line.empty()) continue;
    kept += line + "\n";
    ++rows_;
  }
  in.close();
  if (rows_ < keep_rows)
    throw IoError(file.string() + ": has " + std::to_string(rows_) + " rows, the checkpoint expects " +
                  std::to_string(keep_rows));
  write_text_atomic(file, header + "\n" + kept);
  f_ = std::fopen(file.c_str(), "a");
  if (!f_) throw IoError(file.string() + ": cannot open for appending");
}

SeriesWriter::~SeriesWriter() {
  if (f_) std::fclose(f_);
}

void SeriesWriter::row(std::span<const double> values) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double v = values[i];
    if (std::isfinite(v) && v == std::floor(v) && std::fabs(v) < 1e15)
      std::fprintf(f_, "%s%.0f", i ? "," : "", v);
    else
      std::fprintf(f_, "%s%.9g", i ? "," : "", v);
  }
  std::fprintf(f_, "\n");
  if (std::fflush(f_) != 0) throw IoError(path_.string() + ": write failed");
  ++rows_;
}

int Table::column(const std::string& name) const {
  for (std::size_t k = 0; k < columns.size(); ++k)
    if (columns[k] == name) return static_cast<int>(k);
  return -1;
}

Table read_table(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw IoError(file.string() + ": cannot open");
  Table t;
  std::string line;
  if (!std::getline(in, line)) throw IoError(file.string() + ": empty (no header)");
  {
    std::stringstream h(line);
    for (std::string cell; std::getline(h, cell, ',');) t.columns.push_back(cell);
  }
  long number = 1;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    std::vector<double> row;
    row.reserve(t.columns.size());
    const char* c = line.c_str();
    while (true) {
      char* end = nullptr;
      const double v = std::strtod(c, &end);
      if (end == c || (*end != ',' && *end != '\0'))
        throw IoError(file.string() + ":" + std::to_string(number) + ": a field is not a number");
      row.push_back(v);
      if (*end == '\0') break;
      c = end + 1;
    }
    if (row.size() != t.columns.size())
      throw IoError(file.string() + ":" + std::to_string(number) + ": " + std::to_string(row.size()) + " fields, the header has " +
                    std::to_string(t.columns.size()));
    t.rows.push_back(std::move(row));
  }
  return t;
}

std::string json_escape(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    switch (c) {
      case '"': o += "\\\""; break;
      case '\\': o += "\\\\"; break;
      case '\n': o += "\\n"; break;
      case '\t': o += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char b[8];
          std::snprintf(b, sizeof b, "\\u%04x", c);
          o += b;
        } else {
          o += c;
        }
    }
  }
  return o + "\"";
}

JsonObject& JsonObject::set(const std::string& key, double v) {
  std::ostringstream s;
  s.precision(10);
  if (std::isfinite(v)) s << v;
  else s << "null";
  items_.emplace_back(key, s.str());
  nested_.push_back(false);
  return *this;
}
JsonObject& JsonObject::set(const std::string& key, long v) {
  items_.emplace_back(key, std::to_string(v));
  nested_.push_back(false);
  return *this;
}
JsonObject& JsonObject::set(const std::string& key, bool v) {
  items_.emplace_back(key, v ? "true" : "false");
  nested_.push_back(false);
  return *this;
}
JsonObject& JsonObject::set(const std::string& key, const std::string& v) {
  items_.emplace_back(key, json_escape(v));
  nested_.push_back(false);
  return *this;
}
JsonObject& JsonObject::set(const std::string& key, const std::vector<std::string>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + json_escape(v[i]);
  items_.emplace_back(key, s + "]");
  nested_.push_back(false);
  return *this;
}
JsonObject& JsonObject::set(const std::string& key, const JsonObject& v) {
  items_.emplace_back(key, v.dump(1));
  nested_.push_back(true);
  return *this;
}

std::string JsonObject::dump(int indent) const {
  const std::string pad(static_cast<std::size_t>(2 * (indent + 1)), ' ');
  const std::string end_pad(static_cast<std::size_t>(2 * indent), ' ');
  std::string s = "{\n";
  for (std::size_t i = 0; i < items_.size(); ++i) {
    std::string v = items_[i].second;
    if (nested_[i]) {
      // Re-indent a nested object one level deeper.
      std::string r;
      for (char c : v) {
        r += c;
        if (c == '\n') r += std::string(static_cast<std::size_t>(2 * indent), ' ');
      }
      v = r;
    }
    s += pad + json_escape(items_[i].first) + ": " + v + (i + 1 < items_.size() ? ",\n" : "\n");
  }
  return s + end_pad + "}";
}

}  // namespace scour::io
