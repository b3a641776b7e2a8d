#pragma once
// One name table per enum: the words a case file uses for each value. The case reader, the
// key table's list of choices (`scour keys`, the user guide) and every to_string read the
// same table, so a new value is one line in it.
//
//   inline constexpr std::array kGradientNames{core::Named{Gradient::Paper, "paper"}, ...};
//   core::name_of(kGradientNames, g)        -> "paper"
//   core::from_name(kGradientNames, "min")  -> Gradient::Min (nullopt for no such name)
//   core::choices<kGradientNames>           -> "paper|min|cmps" (a compile-time string)
#include <array>
#include <cstddef>
#include <optional>
#include <string_view>

namespace scour::core {

template <class E>
struct Named {
  E value;
  std::string_view name;
};

template <class E, std::size_t N>
constexpr std::string_view name_of(const std::array<Named<E>, N>& table, E value) {
  for (const auto& n : table)
    if (n.value == value) return n.name;
  return "unknown";
}

template <class E, std::size_t N>
constexpr std::optional<E> from_name(const std::array<Named<E>, N>& table, std::string_view name) {
  for (const auto& n : table)
    if (n.name == name) return n.value;
  return std::nullopt;
}

// A method registry: one entry per variant, the case key's value and the function that
// implements it (fluid/src/gradient/registry.hpp, fluid/src/sources/registry.hpp).
template <class K, class F>
struct Registered {
  K key;
  F function;
};

// The function a registry holds for `key`; null when none is registered.
template <class K, class F, std::size_t N>
constexpr F find_registered(const std::array<Registered<K, F>, N>& registry, K key) {
  for (const auto& e : registry)
    if (e.key == key) return e.function;
  return nullptr;
}

namespace detail {
template <const auto& Table>
constexpr std::size_t joined_size() {
  std::size_t n = 0;
  for (const auto& e : Table) n += e.name.size() + 1;
  return n ? n - 1 : 0;
}
template <const auto& Table>
struct Joined {
  static constexpr std::array<char, joined_size<Table>() + 1> chars = [] {
    std::array<char, joined_size<Table>() + 1> a{};
    std::size_t i = 0;
    for (const auto& e : Table) {
      if (i) a[i++] = '|';
      for (const char c : e.name) a[i++] = c;
    }
    return a;
  }();
};
}  // namespace detail

// The table's names joined by '|' in its order, as the key table lists a key's choices.
template <const auto& Table>
inline constexpr std::string_view choices{detail::Joined<Table>::chars.data(), detail::joined_size<Table>()};

}  // namespace scour::core
