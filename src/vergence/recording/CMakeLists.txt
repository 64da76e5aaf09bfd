# recording: robot-cell recordings as streams of serialised messages (container.h): MCAP,
# rosbag2 (SQLite and MCAP split files with metadata.yaml), ROS 1 bags, the messages import
# reads (messages.h), and the import of a recording into a motion-log folder (import.h).
# zstd, lz4, bz2, zlib (CRC-32), SQLite and yaml-cpp stay private: the commands that import
# load this library on first use.
find_package(PkgConfig REQUIRED)
pkg_check_modules(VERGENCE_RECORDING_DEPS REQUIRED IMPORTED_TARGET libzstd liblz4 sqlite3 zlib)
find_package(BZip2 REQUIRED)
find_library(VERGENCE_LZ4_LIBRARY lz4 REQUIRED)
find_path(VERGENCE_LZ4_INCLUDE_DIR lz4frame.h REQUIRED)
vergence_module(recording SOURCES container.cc file_stream.cc mcap.cc rosbag2.cc
                ros1_bag.cc msg_definition.cc decode.cc messages.cc
                DEPS vergence_util)
target_link_libraries(vergence_recording PRIVATE PkgConfig::VERGENCE_RECORDING_DEPS yaml-cpp)
target_link_libraries(vergence_recording PRIVATE BZip2::BZip2 ${VERGENCE_LZ4_LIBRARY})
target_include_directories(vergence_recording PRIVATE ${VERGENCE_LZ4_INCLUDE_DIR})
# The import (import.h): the transform tree, image folders, images to files, the output folder
# (import_folder.h: its one writer).
target_sources(vergence_recording PRIVATE import.cc import_folder.cc image_folder.cc image_out.cc
               tf_tree.cc)
target_link_libraries(vergence_recording PUBLIC vergence_imaging vergence_io
                      nlohmann_json::nlohmann_json PRIVATE opencv_core opencv_imgproc)
