vergence_module(util SOURCES error.cc atomic_file.cc grid.cc parallel.cc progress.cc statistics.cc suggest.cc memory.cc DEPS Threads::Threads)
