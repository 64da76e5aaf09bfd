# The paper reproduction (`vergence reproduce`): runs the analyses, the calibration and
# the batch manifest and writes reports/paper/.
vergence_module(paper SOURCES certify_check.cc identified_robot.cc index_page.cc paper_report.cc servo_experiments.cc
                DEPS vergence_identify vergence_sim vergence_batch vergence_sim_images vergence_evidence vergence_calibration vergence_calibration_report vergence_report vergence_stability
                     vergence_io vergence_util)
