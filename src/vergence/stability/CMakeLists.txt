vergence_module(stability SOURCES criteria.cc closed_loop.cc planar.cc map.cc map_tally.cc certify.cc compare.cc rig_kernel.cc sampled_kernel.cc discrete.cc sampled_plant.cc margin.cc probability.cc accuracy.cc
                DEPS vergence_control vergence_geometry vergence_util NLopt::nlopt nlohmann_json::nlohmann_json Threads::Threads)
# The planar and rig kernels use plain scalars only, so it may use the build machine's vector
# units without changing any type layout seen by the rest of the program.
set(kernel_flags -fopenmp-simd -O3)
if(VERGENCE_NATIVE_KERNELS)
  list(APPEND kernel_flags -march=native)
endif()
set_source_files_properties(planar.cc rig_kernel.cc sampled_kernel.cc map_tally.cc PROPERTIES COMPILE_OPTIONS "${kernel_flags}")
# The certified maps' interval code at -O3 without -march: no FMA on the x86-64 baseline, and
# -O3 enables no value-changing floating-point transformation (no -ffast-math, no
# reassociation), so the outward rounding of interval.h is unchanged (its comment: it holds
# under FMA contraction too). Not -march=native: certify.cc includes Eigen and the standard
# library, whose inline functions would then come in two builds in one library.
set_source_files_properties(certify.cc PROPERTIES COMPILE_OPTIONS -O3)
