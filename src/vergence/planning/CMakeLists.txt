# planning: which robot poses to record (plan.h: D-, A-, MV- and task-optimal, refinement) and the
# loop's stability as the planner's task (task.h): the one module that knows both calibration
# (the information of a pose) and stability (the loop over a region).
vergence_module(planning SOURCES plan.cc task.cc request.cc
                DEPS vergence_calibration vergence_stability vergence_io vergence_geometry vergence_util
                     Boost::headers)
