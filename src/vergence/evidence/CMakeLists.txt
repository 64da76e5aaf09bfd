# evidence: the simulated experiments whose only output is a report table (reports/calibration.md,
# the paper report's tracking speed), with their Markdown. Nothing a user's program needs links it.
vergence_module(evidence SOURCES comparison.cc handeye_comparison.cc plan_evidence.cc task_evidence.cc
                calibration_markdown.cc tracking_speed.cc board_comparison.cc time_offset_evidence.cc
                DEPS vergence_planning vergence_calibration vergence_calibration_report vergence_report
                     vergence_sim vergence_imaging vergence_io vergence_util opencv_core opencv_calib3d)
