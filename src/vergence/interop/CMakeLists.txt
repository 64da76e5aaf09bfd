# interop: rigs in the files of other tools (rig_formats.h). OpenCV core (FileStorage), yaml-cpp
# and tinyxml2 stay private: io::ReadRig loads this library only for a rig that is not
# vergence.rig/1, so the analysis commands start without them.
vergence_module(interop SOURCES rig_formats.cc internal.cc opencv_storage.cc ros_camera_info.cc
                kalibr.cc transforms.cc
                DEPS vergence_io vergence_geometry vergence_util)
target_link_libraries(vergence_interop PRIVATE opencv_core yaml-cpp tinyxml2::tinyxml2)
