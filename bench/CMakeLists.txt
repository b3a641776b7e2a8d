# Benchmarks (not tests): results go to docs/figures/*.csv and docs/performance.md.
add_executable(ppe_bench ppe_bench.cpp)
target_link_libraries(ppe_bench PRIVATE scour::fluid)
add_executable(ssor_bench ssor_bench.cpp)
target_link_libraries(ssor_bench PRIVATE scour::fluid)

if(SCOUR_FUZZ)
  add_executable(fuzz_case fuzz_case.cpp)
  target_link_libraries(fuzz_case PRIVATE scour::scene)
  target_link_options(fuzz_case PRIVATE -fsanitize=fuzzer)
endif()
