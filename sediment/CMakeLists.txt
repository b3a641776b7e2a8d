# scour::sediment — DEM grains: grain store, contact law, DEM stepper, dry driver.
add_library(scour_sediment
  src/grains.cpp
  src/contact_params.cpp
  src/contact_law.cpp
  src/cell_grid.cpp
  src/dem_solver.cpp
  src/dem_neighbours.cpp
  src/dem_forces.cpp
  src/dem_restart.cpp
  src/probes.cpp
  src/dry_scene.cpp
  src/dry_cases.cpp
)
add_library(scour::sediment ALIAS scour_sediment)
target_include_directories(scour_sediment PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(scour_sediment PUBLIC cxx_std_20)
target_link_libraries(scour_sediment PUBLIC scour::core Eigen3::Eigen OpenMP::OpenMP_CXX)

# Benchmark and parameter sweep (not tests): bench_dem, dem_repose_sweep.
add_executable(bench_dem ${PROJECT_SOURCE_DIR}/bench/dem_bench.cpp)
target_link_libraries(bench_dem PRIVATE scour::sediment)
add_executable(dem_repose_sweep ${PROJECT_SOURCE_DIR}/bench/dem_repose_sweep.cpp)
target_link_libraries(dem_repose_sweep PRIVATE scour::sediment)
