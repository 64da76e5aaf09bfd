# scene: the scene description and the imaging options (plain data, no OpenCV), which the
# servo loop holds in every mode; imaging: rendering, tracking and image files (OpenCV core
# and imgproc, libpng, libjpeg), loaded only where images are made or read.
vergence_module(scene SOURCES scene.cc options.cc DEPS vergence_geometry vergence_util)
vergence_module(imaging SOURCES render.cc tracker.cc image_file.cc
                DEPS vergence_scene vergence_geometry vergence_util opencv_core opencv_imgproc
                     PNG::PNG JPEG::JPEG)
