# recording: robot-cell recordings as message streams (container.h) and the messages import
# reads (messages.h). bz2 and lz4 (ROS 1 bag chunks) stay private.
find_package(BZip2 REQUIRED)
find_library(VERGENCE_LZ4_LIBRARY lz4 REQUIRED)
find_path(VERGENCE_LZ4_INCLUDE_DIR lz4frame.h REQUIRED)
vergence_module(recording SOURCES ros1_bag.cc msg_definition.cc decode.cc messages.cc
                DEPS vergence_util)
target_link_libraries(vergence_recording PRIVATE BZip2::BZip2 ${VERGENCE_LZ4_LIBRARY})
target_include_directories(vergence_recording PRIVATE ${VERGENCE_LZ4_INCLUDE_DIR})
