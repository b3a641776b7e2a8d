add_library(scour_coupling src/probes.cpp src/bed.cpp src/boundaries.cpp src/erosion.cpp src/simulation.cpp src/planar_parts.cpp src/checkpoint.cpp src/grain_forces.cpp src/grain_phase.cpp src/resettle.cpp src/drain.cpp src/slump.cpp)
add_library(scour::coupling ALIAS scour_coupling)
target_include_directories(scour_coupling PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(scour_coupling PUBLIC scour::fluid scour::sediment scour::io PRIVATE CGAL::CGAL)
# CGAL's least-squares fit diagonalises with Eigen when CGAL_EIGEN3_ENABLED is set.
include(CGAL_Eigen3_support)
if(TARGET CGAL::Eigen3_support)
  target_link_libraries(scour_coupling PRIVATE CGAL::Eigen3_support)
endif()
