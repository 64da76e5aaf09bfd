# report: figures as data (plot.h), map/servo/summary outputs (no OpenCV); render: drawing and
# PNG encoding (OpenCV core + imgproc, libpng), loaded the first time a figure is drawn;
# calibration_report: the text and figures of one calibration and one plan (calibrate --report,
# plan-calibration --png, the paper report's calibration table).
vergence_module(report SOURCES plot.cc map_output.cc accuracy_output.cc contour.cc servo_figure.cc summary_json.cc
                DEPS vergence_sim vergence_stability vergence_io vergence_util)
vergence_module(render SOURCES plot_render.cc
                DEPS vergence_report vergence_imaging vergence_util opencv_core opencv_imgproc)
vergence_module(calibration_report SOURCES calibration_report.cc
                DEPS vergence_report vergence_calibration vergence_planning vergence_util)
