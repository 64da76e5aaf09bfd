# A program built against an installed vergence (find_package): loads a rig, maps the
# stability of the loop with a perturbed calibration over a plane, prints the stable fraction.
#   cmake -S examples/consumer -B build-consumer -DCMAKE_PREFIX_PATH=/usr/local
cmake_minimum_required(VERSION 3.25)
project(vergence_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(vergence 0.1 REQUIRED)
add_executable(stable_fraction stable_fraction.cc)
target_link_libraries(stable_fraction PRIVATE vergence::stability vergence::io)
