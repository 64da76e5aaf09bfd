# recording: robot-cell recordings as streams of serialised messages (container.h): MCAP,
# rosbag2 (SQLite and MCAP split files with metadata.yaml). zstd, lz4, zlib (CRC-32), SQLite
# and yaml-cpp stay private: the commands that import load this library on first use.
find_package(PkgConfig REQUIRED)
pkg_check_modules(VERGENCE_RECORDING_DEPS REQUIRED IMPORTED_TARGET libzstd liblz4 sqlite3 zlib)
vergence_module(recording SOURCES container.cc file_stream.cc mcap.cc rosbag2.cc
                DEPS vergence_util)
target_link_libraries(vergence_recording PRIVATE PkgConfig::VERGENCE_RECORDING_DEPS yaml-cpp)
