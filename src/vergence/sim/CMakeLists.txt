vergence_module(sim SOURCES servo_loop.cc DEPS vergence_control vergence_geometry vergence_util)
