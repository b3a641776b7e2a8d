add_executable(scour main.cpp run.cpp dry_run.cpp thread_governor.cpp ensemble.cpp ensemble_stats.cpp)
target_link_libraries(scour PRIVATE scour::coupling scour::scene scour::io scour::fluid scour::sediment CLI11::CLI11 Boost::headers)
target_compile_definitions(scour PRIVATE SCOUR_VERSION="${PROJECT_VERSION}")
