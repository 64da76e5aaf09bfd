vergence_module(calibration SOURCES calibrate.cc comparison.cc handeye_baseline.cc initialise.cc plan.cc plan_evidence.cc problem.cc quality.cc simulate.cc solver_log.cc
                track_markers.cc
                DEPS vergence_geometry vergence_io vergence_imaging vergence_util Ceres::ceres
                     opencv_core opencv_calib3d opencv_imgproc opencv_aruco)
# calibration_task: the loop's stability as the planner's task (task.h): the one layer that knows
# both the planner and the stability module.
vergence_module(calibration_task SOURCES task.cc
                DEPS vergence_calibration vergence_stability vergence_util)
