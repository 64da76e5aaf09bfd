vergence_module(geometry SOURCES camera.cc rig.cc stereo.cc perturb.cc rig_parameter.cc
                DEPS vergence_util Eigen3::Eigen)
