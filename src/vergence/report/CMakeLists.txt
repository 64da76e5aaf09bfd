vergence_module(report SOURCES plot.cc map_output.cc contour.cc servo_figure.cc DEPS vergence_sim vergence_stability vergence_io vergence_util opencv_core opencv_imgproc opencv_imgcodecs)
