# libFuzzer targets (issue 11 §1), built only with -DVERGENCE_FUZZ=ON and clang
# (scripts/fuzz.sh configures build-asan/: the libraries with
# -fsanitize=fuzzer-no-link,address,undefined, these targets also with -fsanitize=fuzzer).
# One target per parser of user text; corpus/<target>/ holds the seeds and the regression
# inputs, dict/<target>.dict the format's words.
function(vergence_fuzz_target name)
  add_executable(${name}_fuzz ${name}_fuzz.cc)
  target_link_libraries(${name}_fuzz PRIVATE ${ARGN})
  target_compile_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
  target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${name}_fuzz PRIVATE VERGENCE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_property(GLOBAL APPEND PROPERTY vergence_fuzz_targets ${name}_fuzz)
endfunction()

vergence_fuzz_target(motions_csv vergence_io)
vergence_fuzz_target(point_observations_csv vergence_io)
vergence_fuzz_target(rig_json vergence_io)
vergence_fuzz_target(covariance_json vergence_io)
vergence_fuzz_target(region_points_csv vergence_io)
vergence_fuzz_target(grid_spec vergence_util)
vergence_fuzz_target(perturbation vergence_geometry vergence_io)
vergence_fuzz_target(servo_fault vergence_sim vergence_io)
vergence_fuzz_target(margin_family vergence_stability vergence_io)
vergence_fuzz_target(margin_region vergence_stability)
vergence_fuzz_target(manifest vergence_batch)
vergence_fuzz_target(mcap_reader vergence_recording)
vergence_fuzz_target(ros1_bag_reader vergence_recording)
vergence_fuzz_target(cdr_decoder vergence_recording)
vergence_fuzz_target(image_folder_reader vergence_recording)

get_property(targets GLOBAL PROPERTY vergence_fuzz_targets)
add_custom_target(fuzz_targets DEPENDS ${targets})
vergence_fuzz_target(loop_files vergence_identify)
