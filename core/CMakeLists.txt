# scour::core — what every module shares and no module owns: the one parameter-check helper,
# the enum name tables' helpers and the physical constants. Header-only, no dependencies, so
# that fluid and sediment can use it and still know nothing of each other.
add_library(scour_core INTERFACE)
add_library(scour::core ALIAS scour_core)
target_include_directories(scour_core INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(scour_core INTERFACE cxx_std_20)
