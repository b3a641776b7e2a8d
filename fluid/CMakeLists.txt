add_library(scour_fluid
  src/particles.cpp
  src/kernel.cpp
  src/neighbour_grid.cpp
  src/operators.cpp
  src/ppe.cpp
  src/pressure_solver.cpp
  src/amg_cg.cpp
  src/ssor_cg.cpp
  src/fluid_solver.cpp)
# The SSOR kernels are built twice, baseline and AVX2 + FMA, and must give the same bits: no
# product may be fused into a multiply-add except where the code asks for one.
set_source_files_properties(src/ssor_cg.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
add_library(scour::fluid ALIAS scour_fluid)
target_include_directories(scour_fluid PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(scour_fluid PUBLIC scour::core Eigen3::Eigen OpenMP::OpenMP_CXX SuiteSparse::cholmod)
