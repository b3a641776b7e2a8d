#pragma once
// The one table of case keys: type, unit, default, range, choices and meaning. The case
// reader validates against it, `scour keys` prints it and the user guide is checked against
// it by a test. The keys of the fluid, sediment and coupling params structs take their name,
// unit and range from those modules' key declarations (scour/<module>/keys.hpp), which the
// structs' validate() check too; choices come from the enums' name tables
// (core/names.hpp); the table's defaults are checked against the structs' by
// tests/unit/test_scene_keys.cpp.
#include "scour/core/names.hpp"
#include "scour/core/param.hpp"

#include <array>

#include <limits>
#include <span>
#include <string_view>

namespace scour::scene {

enum class KeyType { Number, Integer, Boolean, String, Vector, VectorList };
inline constexpr std::array kKeyTypeNames{
    core::Named{KeyType::Number, "number"}, core::Named{KeyType::Integer, "integer"},
    core::Named{KeyType::Boolean, "boolean"}, core::Named{KeyType::String, "string"},
    core::Named{KeyType::Vector, "vector"}, core::Named{KeyType::VectorList, "list of vectors"}};
inline std::string_view to_string(KeyType t) { return core::name_of(kKeyTypeNames, t); }

struct KeySpec {
  std::string_view key;            // dotted path; "water[]." marks an array of tables
  KeyType type;
  std::string_view unit;           // SI unit, "-" for none
  std::string_view default_value;  // TOML literal; "" required; "auto" computed (see description)
  core::Range range{};
  std::string_view choices;        // "a|b|c" for strings
  std::string_view description;
};

std::span<const KeySpec> case_keys();
const KeySpec* find_key(std::string_view key);

}  // namespace scour::scene
