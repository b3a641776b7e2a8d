#pragma once
// Typed, validated access to a parsed TOML case, driven by the key table (keys.hpp).
// Every value read is also written to the resolved table, so the resolved case lists every
// key with its default filled in. Keys never read are reported as unknown.
#include "scour/core/names.hpp"
#include "scour/scene/case.hpp"
#include "scour/scene/keys.hpp"

#include <toml++/toml.h>

#include <array>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace scour::scene {

class Reader;

// A table of the input (possibly absent) with its path, and the matching resolved table.
class Scope {
 public:
  double number(std::string_view key);
  // Returns the value, or `fallback` when the key is absent and its default is "auto".
  double number_or(std::string_view key, double fallback);
  long integer(std::string_view key);
  long integer_or(std::string_view key, long fallback);
  bool boolean(std::string_view key);
  bool boolean_or(std::string_view key, bool fallback);
  std::string string(std::string_view key);
  std::string string_or(std::string_view key, const std::string& fallback);
  // A string key whose choices are a name table (core/names.hpp): the value the name stands
  // for; choice_or's fallback is the value a preset or the caller chose.
  template <class E, std::size_t N>
  E choice(std::string_view key, const std::array<core::Named<E>, N>& names) {
    return named(key, names, string(key));
  }
  template <class E, std::size_t N>
  E choice_or(std::string_view key, const std::array<core::Named<E>, N>& names, E fallback) {
    return named(key, names, string_or(key, std::string(core::name_of(names, fallback))));
  }
  Vec3 vector(std::string_view key, int dim);
  Vec3 vector_or(std::string_view key, int dim, const Vec3& fallback);
  std::vector<Vec3> vector_list(std::string_view key, int dim, std::size_t min_points);
  bool has(std::string_view key) const;

  Scope section(std::string_view name);
  std::vector<Scope> list(std::string_view name);

  // "file:line: key" for messages about this scope's key (or the scope itself).
  std::string where(std::string_view key = {}) const;
  int line() const;
  [[noreturn]] void fail(std::string_view key, const std::string& message) const;

 private:
  friend class Reader;
  Scope(Reader* r, const toml::table* in, toml::table* out, std::string path, std::string spec)
      : reader_(r), in_(in), out_(out), path_(std::move(path)), spec_(std::move(spec)) {}
  const toml::node* get(std::string_view key) const;
  const KeySpec& spec(std::string_view key) const;
  const toml::node* value_or_default(std::string_view key, toml::table& holder, bool& is_auto);
  void check_range(std::string_view key, double v) const;
  void record(std::string_view key);
  template <class E, std::size_t N>
  E named(std::string_view key, const std::array<core::Named<E>, N>& names, const std::string& v) const {
    if (const auto e = core::from_name(names, v)) return *e;
    // string() has checked v against the key table's choices: they are not this table's names.
    throw std::logic_error("case key " + spec_ + std::string(key) + ": its choices are not its name table's");
  }

  Reader* reader_;
  const toml::table* in_;
  toml::table* out_;
  std::string path_;  // "water[2]." style, as the user wrote it
  std::string spec_;  // "water[]." style, as in the key table
};

class Reader {
 public:
  Reader(const toml::table& in, std::string origin, std::set<std::string> set_keys);
  Scope root();
  // Throws CaseError for the first key that was never read.
  void check_unknown() const;
  const toml::table& resolved() const { return out_; }
  const std::string& origin() const { return origin_; }
  // A validate() message ("KEY = VALUE: expected ...") prefixed with where KEY was given:
  // "file:line: ", "--set ", or the file alone (a default, or a key in an array of tables).
  std::string located(std::string_view message) const;

 private:
  friend class Scope;
  void walk(const toml::table& t, const std::string& path, const std::string& spec) const;
  const toml::table& in_;
  toml::table out_;
  std::string origin_;
  std::set<std::string> set_keys_;  // keys given by --set (their messages say so)
  std::set<std::string> seen_;      // full paths read
  toml::table empty_;
};

}  // namespace scour::scene
