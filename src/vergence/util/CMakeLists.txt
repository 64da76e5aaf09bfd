vergence_module(util SOURCES error.cc atomic_file.cc grid.cc progress.cc DEPS Threads::Threads)
