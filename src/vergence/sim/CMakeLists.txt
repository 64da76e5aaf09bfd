# sim: the servo loop in both modes, faults, validation (no OpenCV); sim_images: the image
# mode's front (rendered images, corner trackers), loaded
# by the loop the first time a run uses images (servo_parts.h MakeImageFront).
vergence_module(sim SOURCES servo_loop.cc servo_parts.cc robot.cc faults.cc scene_layout.cc validate.cc
                DEPS vergence_scene vergence_stability vergence_control vergence_geometry
                     vergence_util)
vergence_module(sim_images SOURCES image_front.cc
                DEPS vergence_sim vergence_imaging vergence_geometry vergence_util)
