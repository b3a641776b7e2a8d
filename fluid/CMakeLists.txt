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
add_library(scour::fluid ALIAS scour_fluid)
target_include_directories(scour_fluid PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(scour_fluid PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX SuiteSparse::cholmod)
