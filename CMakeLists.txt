cmake_minimum_required(VERSION 3.25)
project(vergence VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
# The modules are shared libraries (lib/libvergence_<module>.so), so that a command loads
# only what it needs (and the Python module links them): the analysis path never maps Ceres or OpenCV (util/library.h).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
include(GNUInstallDirs)
# Installed: bin/vergence and every libvergence_*.so in one lib folder (the libraries loaded
# on use are found beside libvergence_util.so).
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

option(VERGENCE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(VERGENCE_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
# The grid kernels (plain scalars, no Eigen types across their interface) are
# compiled for the build machine's vector units; everything else stays generic so
# that Eigen's alignment matches the Debian-built Ceres.
option(VERGENCE_NATIVE_KERNELS "Compile the map kernels with -march=native" ON)
# libFuzzer targets of the parsers (tests/fuzz/; clang only: scripts/fuzz.sh).
option(VERGENCE_FUZZ "Build the libFuzzer targets in tests/fuzz" OFF)

# Python bindings (python/, `import vergence`): on by default where pybind11 and the
# Python headers are found. Debian's packages (pybind11, NumPy, pytest) are for the system
# interpreter, so that is the one used unless Python3_EXECUTABLE says otherwise.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python for the bindings and their tests")
endif()
find_package(Python3 3.9 COMPONENTS Interpreter Development.Module QUIET)
if(Python3_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
if(Python3_FOUND AND pybind11_FOUND)
  set(vergence_python_default ON)
else()
  set(vergence_python_default OFF)
  message(STATUS "vergence: Python bindings off (need pybind11-dev, python3-pybind11, python3-dev)")
endif()
option(VERGENCE_PYTHON "Build the Python module (python/, import vergence)" ${vergence_python_default})

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(Boost 1.74 REQUIRED)  # Boost.Math (header-only): gamma and normal quantiles
find_package(NLopt REQUIRED)
# OpenCV for what only it does (drawing, ArUco, PnP); PNG and JPEG files through libpng and
# libjpeg (imaging/image_file.h): OpenCV's codec stack alone loads 117 more shared libraries.
find_package(OpenCV REQUIRED COMPONENTS core imgproc calib3d aruco)
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
find_package(CLI11 REQUIRED)
# Rig files of other tools (src/vergence/interop): ROS, Kalibr and easy_handeye2 YAML, MoveIt
# launch files and URDF.
find_package(yaml-cpp REQUIRED)
find_package(tinyxml2 REQUIRED)
# AprilTag families and detector (boards: src/vergence/board, their detection in calibration).
find_package(apriltag REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)
if(VERGENCE_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  include(GoogleTest)
endif()
if(VERGENCE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
# Calls inside a module library stay direct (no PLT), as they were in static libraries.
add_compile_options(-fno-semantic-interposition)
# Only the libraries a binary uses become its dependencies (start-up time).
add_link_options(LINKER:--as-needed)

# vergence_module(NAME SOURCES ... DEPS ...): one shared library per module,
# target vergence_<NAME> (lib/libvergence_<NAME>.so), include root src/.
function(vergence_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(vergence_${name} SHARED ${ARG_SOURCES})
  # Installed and exported as vergence::<NAME> (find_package(vergence)); the same name works
  # inside this build.
  add_library(vergence::${name} ALIAS vergence_${name})
  set_target_properties(vergence_${name} PROPERTIES EXPORT_NAME ${name})
  install(TARGETS vergence_${name} EXPORT vergenceTargets
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  target_include_directories(vergence_${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>
                                                     $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(vergence_${name} PUBLIC ${ARG_DEPS})
endfunction()

add_subdirectory(src/vergence)
add_subdirectory(apps)

# The installable C++ library: headers, the module libraries and a CMake package
# (find_package(vergence) -> vergence::geometry, vergence::stability, ...; examples/consumer).
install(DIRECTORY src/vergence DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
include(CMakePackageConfigHelpers)
set(VERGENCE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/vergence)
install(EXPORT vergenceTargets NAMESPACE vergence:: DESTINATION ${VERGENCE_CMAKE_DIR})
configure_package_config_file(cmake/vergenceConfig.cmake.in
                              ${CMAKE_BINARY_DIR}/vergenceConfig.cmake
                              INSTALL_DESTINATION ${VERGENCE_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/vergenceConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/vergenceConfig.cmake
              ${CMAKE_BINARY_DIR}/vergenceConfigVersion.cmake
        DESTINATION ${VERGENCE_CMAKE_DIR})

# A Debian package of the installed tree: `cpack -G DEB` in the build folder
# (tests/install/deb_test.sh builds one, installs it into a scratch root and runs it).
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME vergence)
set(CPACK_PACKAGE_VENDOR "vergence")
set(CPACK_PACKAGE_CONTACT "vergence developers <vergence@invalid>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "stereo rig calibration and stability analysis of stereo visual servoing")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)  # Depends: from the libraries the files link
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS_PRIVATE_DIRS ${CMAKE_LIBRARY_OUTPUT_DIRECTORY})
include(CPack)
if(VERGENCE_PYTHON)
  add_subdirectory(python)
endif()
if(VERGENCE_BUILD_TESTS OR VERGENCE_BUILD_BENCHMARKS)
  add_subdirectory(tests/testing)
endif()
if(VERGENCE_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(VERGENCE_BUILD_BENCHMARKS)
  add_subdirectory(tests/benchmarks)
endif()
if(VERGENCE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
