#pragma once
// A parameter's range and the one check that every params struct's validate() makes with it.
// The ranges of the case keys live next to the structs they fill (fluid/keys.hpp,
// sediment/keys.hpp, coupling/keys.hpp) as core::Param values; scene's key table states
// them from there, so the reader, `scour keys` and validate() read the same numbers.
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

namespace scour::core {

struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false, max_open = false;  // exclusive bounds

  constexpr bool contains(double v) const {
    return (min_open ? v > min : v >= min) && (max_open ? v < max : v <= max);
  }
  bool bounded() const { return std::isfinite(min) || std::isfinite(max); }
  // "[a, b]", "(a, b]", "> a", ">= a", "< b", "<= b"; "" when unbounded.
  std::string text() const {
    std::ostringstream s;
    const bool lo = std::isfinite(min), hi = std::isfinite(max);
    if (lo && hi) s << (min_open ? "(" : "[") << min << ", " << max << (max_open ? ")" : "]");
    else if (lo) s << (min_open ? "> " : ">= ") << min;
    else if (hi) s << (max_open ? "< " : "<= ") << max;
    return s.str();
  }
};

inline constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr Range closed(double a, double b) { return {a, b, false, false}; }
constexpr Range open(double a, double b) { return {a, b, true, true}; }
constexpr Range open_closed(double a, double b) { return {a, b, true, false}; }  // (a, b]
constexpr Range closed_open(double a, double b) { return {a, b, false, true}; }  // [a, b)
constexpr Range above(double a) { return {a, kInf, true, false}; }               // > a
constexpr Range at_least(double a) { return {a, kInf, false, false}; }           // >= a

// A case key as the module that owns it declares it: dotted name, SI unit ("-" for none,
// "spacing" for multiples of l0) and range.
struct Param {
  std::string_view key;
  std::string_view unit;
  Range range;
  // "RANGE UNIT", as messages and the key reference write it.
  std::string expected() const {
    std::string e = range.text();
    if (!unit.empty() && unit != "-") e.append(1, ' ').append(unit);
    return e;
  }
};

// The one check: throws std::invalid_argument("KEY = VALUE: expected EXPECTED") unless ok.
inline void require(bool ok, std::string_view key, double value, std::string_view expected) {
  if (ok) return;
  std::ostringstream s;
  s << key << " = " << value << ": expected " << expected;
  throw std::invalid_argument(s.str());
}

// The same for a declared parameter: its value must be finite and inside its range.
inline void require(const Param& p, double value) {
  require(std::isfinite(value) && p.range.contains(value), p.key, value, p.expected());
}

}  // namespace scour::core
