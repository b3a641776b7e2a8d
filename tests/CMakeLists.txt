# Every tests/unit/*.cpp and tests/validation/*.cpp becomes one GoogleTest executable,
# so adding a test is adding a file. Labels: unit, validation; a file whose name ends in
# _long.cpp is labelled long instead (full-resolution runs, left out of CI).
find_package(GTest REQUIRED)
include(GoogleTest)

# A file named test_<module>_*.cpp links only scour::<module> (so a module's tests build
# while another module is mid-change); any other test file links every library.
set(SCOUR_ALL_LIBS scour::coupling scour::scene scour::io scour::fluid scour::sediment)

function(scour_add_tests dir label)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  foreach(src IN LISTS sources)
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    set(libs ${SCOUR_ALL_LIBS})
    foreach(module fluid sediment coupling scene io)
      if(name MATCHES "^test_${module}_")
        set(libs scour::${module})
      endif()
    endforeach()
    target_link_libraries(${name} PRIVATE ${libs} GTest::gtest GTest::gtest_main)
    if(NOT name MATCHES "^test_(fluid|sediment|coupling|scene|io)_")
      add_dependencies(${name} scour)
    endif()
    target_compile_definitions(${name} PRIVATE
      SCOUR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      SCOUR_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
      SCOUR_EXE="$<TARGET_FILE:scour>")
    set(labels ${label})
    if(name MATCHES "_long$")
      set(labels long)
    endif()
    gtest_discover_tests(${name} PROPERTIES LABELS "${labels}" DISCOVERY_TIMEOUT 60
                         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  endforeach()
endfunction()

scour_add_tests(unit unit)
scour_add_tests(validation validation)

# The command line's thread governor is part of the executable, not of a library.
target_sources(test_app_threads PRIVATE ${PROJECT_SOURCE_DIR}/app/thread_governor.cpp)
target_include_directories(test_app_threads PRIVATE ${PROJECT_SOURCE_DIR}/app)

# The ensemble's statistics are part of the executable too.
target_sources(test_app_ensemble PRIVATE ${PROJECT_SOURCE_DIR}/app/ensemble_stats.cpp)
target_include_directories(test_app_ensemble PRIVATE ${PROJECT_SOURCE_DIR}/app)
target_link_libraries(test_app_ensemble PRIVATE Boost::headers)
