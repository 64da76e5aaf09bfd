vergence_module(sim SOURCES servo_loop.cc servo_parts.cc robot.cc faults.cc scene_layout.cc validate.cc
                        tracking_speed.cc image_front.cc
                DEPS vergence_imaging vergence_stability vergence_control vergence_geometry
                     vergence_util)
