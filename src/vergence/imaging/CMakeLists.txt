vergence_module(imaging SOURCES scene.cc render.cc tracker.cc
                DEPS vergence_geometry vergence_util opencv_core opencv_imgproc)
