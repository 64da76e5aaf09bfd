# vergence_testing: helpers shared by the tests and benchmarks (paper-like and random
# rigs, random stereo views, numerical Jacobians, shell runs of the binary). The
# InputError matchers need GoogleTest and are built only with the tests.
add_library(vergence_testing STATIC rigs.cc shell.cc)
target_include_directories(vergence_testing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(vergence_testing PUBLIC vergence_geometry vergence_io util)
target_compile_definitions(vergence_testing PRIVATE VERGENCE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(TARGET GTest::gtest)
  target_sources(vergence_testing PRIVATE input_error.cc)
  target_link_libraries(vergence_testing PUBLIC GTest::gtest)
endif()
