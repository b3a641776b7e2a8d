#include "reader.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace scour::scene {

namespace {
std::string fmt_num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> d(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) d[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t prev = d[0];
    d[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cur = d[j];
      d[j] = std::min({d[j] + 1, d[j - 1] + 1, prev + (a[i - 1] == b[j - 1] ? 0 : 1)});
      prev = cur;
    }
  }
  return d[b.size()];
}

std::string type_phrase(const KeySpec& k, int dim = 0) {
  std::string t;
  switch (k.type) {
    case KeyType::Number: t = "a number"; break;
    case KeyType::Integer: t = "an integer"; break;
    case KeyType::Boolean: t = "true or false"; break;
    case KeyType::String: t = "a string"; break;
    case KeyType::Vector: t = dim ? "an array of " + std::to_string(dim) + " numbers" : "an array of numbers"; break;
    case KeyType::VectorList: t = "an array of points"; break;
  }
  if (!k.unit.empty() && k.unit != "-") t += " (" + std::string(k.unit) + ")";
  return t;
}
}  // namespace

Reader::Reader(const toml::table& in, std::string origin, std::set<std::string> set_keys)
    : in_(in), origin_(std::move(origin)), set_keys_(std::move(set_keys)) {}

Scope Reader::root() { return Scope(this, &in_, &out_, "", ""); }

void Reader::check_unknown() const { walk(in_, "", ""); }

std::string Reader::located(std::string_view message) const {
  const std::string key(message.substr(0, message.find(" = ")));
  if (set_keys_.count(key)) return "--set " + std::string(message);
  std::string where = origin_;
  if (const toml::node* n = in_.at_path(key).node(); n && n->source().begin.line > 0)
    where += ":" + std::to_string(n->source().begin.line);
  return where + ": " + std::string(message);
}

void Reader::walk(const toml::table& t, const std::string& path, const std::string& spec) const {
  for (auto&& [k, v] : t) {
    const std::string full = path + std::string(k.str());
    const std::string sp = spec + std::string(k.str());
    const bool seen = seen_.count(full) > 0;
    if (seen && v.is_table()) {
      walk(*v.as_table(), full + ".", sp + ".");
      continue;
    }
    if (seen && v.is_array_of_tables()) {
      const auto& arr = *v.as_array();
      for (std::size_t i = 0; i < arr.size(); ++i)
        walk(*arr[i].as_table(), full + "[" + std::to_string(i) + "].", sp + "[].");
      continue;
    }
    if (seen) continue;
    // Suggest the closest known key.
    std::string_view best;
    std::size_t best_d = 4;
    for (const auto& ks : case_keys()) {
      const std::size_t d = edit_distance(sp, ks.key);
      if (d < best_d) best_d = d, best = ks.key;
    }
    std::string where = set_keys_.count(full) ? "--set " + full
                                              : origin_ + ":" + std::to_string(v.source().begin.line) + ": " + full;
    std::string msg = where + ": unknown key";
    if (!best.empty()) msg += " (did you mean '" + std::string(best) + "'?)";
    throw CaseError(msg);
  }
}

const toml::node* Scope::get(std::string_view key) const { return in_ ? in_->get(key) : nullptr; }

bool Scope::has(std::string_view key) const { return get(key) != nullptr; }

const KeySpec& Scope::spec(std::string_view key) const {
  const KeySpec* k = find_key(spec_ + std::string(key));
  if (!k) throw std::logic_error("case key not in the key table: " + spec_ + std::string(key));
  return *k;
}

int Scope::line() const { return in_ ? static_cast<int>(in_->source().begin.line) : 0; }

std::string Scope::where(std::string_view key) const {
  const std::string full = path_ + std::string(key);
  if (reader_->set_keys_.count(full)) return "--set " + full;
  int ln = line();
  if (const toml::node* n = get(key)) ln = static_cast<int>(n->source().begin.line);
  std::string w = reader_->origin_;
  if (ln > 0) w += ":" + std::to_string(ln);
  if (!full.empty()) w += ": " + (key.empty() && !full.empty() && full.back() == '.' ? full.substr(0, full.size() - 1) : full);
  return w;
}

void Scope::fail(std::string_view key, const std::string& message) const {
  throw CaseError(where(key) + ": " + message);
}

void Scope::record(std::string_view key) { reader_->seen_.insert(path_ + std::string(key)); }

const toml::node* Scope::value_or_default(std::string_view key, toml::table& holder, bool& is_auto) {
  is_auto = false;
  record(key);
  if (const toml::node* n = get(key)) return n;
  const KeySpec& k = spec(key);
  if (k.default_value.empty()) fail(key, "required key is missing (expected " + type_phrase(k) + ")");
  if (k.default_value == "auto" || k.default_value == "preset") {
    is_auto = true;
    return nullptr;
  }
  holder = toml::parse("v = " + std::string(k.default_value));
  return holder.get("v");
}

void Scope::check_range(std::string_view key, double v) const {
  const KeySpec& k = spec(key);
  if (!std::isfinite(v) || !k.range.contains(v))
    fail(key, "expected a value " + core::Param{k.key, k.unit, k.range}.expected() + ", got " + fmt_num(v));
}

namespace {
// A TOML number as a double. toml++ refuses value<double>() of an integer that a double does
// not hold exactly (|i| > 2^53); a case value that large is converted (and range-checked).
double to_double(const toml::node& n) {
  if (const auto* i = n.as_integer()) return static_cast<double>(i->get());
  return n.value<double>().value_or(std::numeric_limits<double>::quiet_NaN());
}
}  // namespace

double Scope::number_or(std::string_view key, double fallback) {
  toml::table holder;
  bool is_auto = false;
  const toml::node* n = value_or_default(key, holder, is_auto);
  double v = fallback;
  if (!is_auto) {
    if (!n->is_number()) {
      std::ostringstream t;
      t << n->type();
      fail(key, "expected " + type_phrase(spec(key)) + ", got " + t.str());
    }
    v = to_double(*n);
  }
  check_range(key, v);
  out_->insert_or_assign(key, v);
  return v;
}

double Scope::number(std::string_view key) { return number_or(key, std::numeric_limits<double>::quiet_NaN()); }

long Scope::integer_or(std::string_view key, long fallback) {
  toml::table holder;
  bool is_auto = false;
  const toml::node* n = value_or_default(key, holder, is_auto);
  long v = fallback;
  if (!is_auto) {
    if (!n->is_integer()) fail(key, "expected " + type_phrase(spec(key)));
    v = static_cast<long>(n->value<std::int64_t>().value());
  }
  check_range(key, static_cast<double>(v));
  out_->insert_or_assign(key, static_cast<std::int64_t>(v));
  return v;
}

long Scope::integer(std::string_view key) { return integer_or(key, 0); }

bool Scope::boolean_or(std::string_view key, bool fallback) {
  toml::table holder;
  bool is_auto = false;
  const toml::node* n = value_or_default(key, holder, is_auto);
  bool v = fallback;
  if (!is_auto) {
    if (!n->is_boolean()) fail(key, "expected true or false");
    v = n->value<bool>().value();
  }
  out_->insert_or_assign(key, v);
  return v;
}

bool Scope::boolean(std::string_view key) { return boolean_or(key, false); }

std::string Scope::string_or(std::string_view key, const std::string& fallback) {
  toml::table holder;
  bool is_auto = false;
  const toml::node* n = value_or_default(key, holder, is_auto);
  std::string v = fallback;
  if (!is_auto) {
    if (!n->is_string()) fail(key, "expected a string");
    v = n->value<std::string>().value();
  }
  const KeySpec& k = spec(key);
  if (!k.choices.empty()) {
    bool ok = false;
    std::string_view c = k.choices;
    while (!c.empty()) {
      const auto bar = c.find('|');
      if (c.substr(0, bar) == v) ok = true;
      if (bar == std::string_view::npos) break;
      c.remove_prefix(bar + 1);
    }
    if (!ok) fail(key, "expected one of " + std::string(k.choices) + ", got '" + v + "'");
  }
  out_->insert_or_assign(key, v);
  return v;
}

std::string Scope::string(std::string_view key) { return string_or(key, ""); }

namespace {
bool read_point(const toml::node& n, int dim, Vec3& out) {
  const toml::array* a = n.as_array();
  if (!a || a->size() != static_cast<std::size_t>(dim)) return false;
  out = {0, 0, 0};
  for (int k = 0; k < dim; ++k) {
    const toml::node& e = (*a)[static_cast<std::size_t>(k)];
    if (!e.is_number()) return false;
    out[static_cast<std::size_t>(k)] = to_double(e);
    if (!std::isfinite(out[static_cast<std::size_t>(k)])) return false;
  }
  return true;
}
toml::array to_array(const Vec3& v, int dim) {
  toml::array a;
  for (int k = 0; k < dim; ++k) a.push_back(v[static_cast<std::size_t>(k)]);
  return a;
}
}  // namespace

Vec3 Scope::vector_or(std::string_view key, int dim, const Vec3& fallback) {
  toml::table holder;
  bool is_auto = false;
  const toml::node* n = value_or_default(key, holder, is_auto);
  Vec3 v = fallback;
  if (!is_auto && !read_point(*n, dim, v)) fail(key, "expected " + type_phrase(spec(key), dim));
  out_->insert_or_assign(key, to_array(v, dim));
  return v;
}

Vec3 Scope::vector(std::string_view key, int dim) { return vector_or(key, dim, Vec3{0, 0, 0}); }

std::vector<Vec3> Scope::vector_list(std::string_view key, int dim, std::size_t min_points) {
  toml::table holder;
  bool is_auto = false;
  const toml::node* n = value_or_default(key, holder, is_auto);
  std::vector<Vec3> pts;
  const toml::array* a = n ? n->as_array() : nullptr;
  if (!a) fail(key, "expected an array of points, each an array of " + std::to_string(dim) + " numbers (m)");
  toml::array out;
  for (const auto& e : *a) {
    Vec3 p;
    if (!read_point(e, dim, p)) fail(key, "expected an array of points, each an array of " + std::to_string(dim) + " numbers (m)");
    pts.push_back(p);
    out.push_back(to_array(p, dim));
  }
  if (pts.size() < min_points) fail(key, "expected at least " + std::to_string(min_points) + " points, got " + std::to_string(pts.size()));
  out_->insert_or_assign(key, std::move(out));
  return pts;
}

Scope Scope::section(std::string_view name) {
  const toml::node* n = get(name);
  if (n && !n->is_table()) fail(name, "expected a table [" + path_ + std::string(name) + "]");
  record(name);
  // A section opened twice keeps what the first reading resolved.
  if (!out_->get(name) || !out_->get(name)->is_table()) out_->insert_or_assign(name, toml::table{});
  toml::table* out = out_->get(name)->as_table();
  return Scope(reader_, n ? n->as_table() : &reader_->empty_, out, path_ + std::string(name) + ".",
               spec_ + std::string(name) + ".");
}

std::vector<Scope> Scope::list(std::string_view name) {
  std::vector<Scope> items;
  const toml::node* n = get(name);
  if (!n) return items;
  if (!n->is_array_of_tables())
    fail(name, "expected an array of tables [[" + path_ + std::string(name) + "]]");
  record(name);
  out_->insert_or_assign(name, toml::array{});
  toml::array* out = out_->get(name)->as_array();
  const toml::array& arr = *n->as_array();
  for (std::size_t i = 0; i < arr.size(); ++i) out->push_back(toml::table{});
  for (std::size_t i = 0; i < arr.size(); ++i)
    items.push_back(Scope(reader_, arr[i].as_table(), (*out)[i].as_table(),
                          path_ + std::string(name) + "[" + std::to_string(i) + "].",
                          spec_ + std::string(name) + "[]."));
  return items;
}

}  // namespace scour::scene
