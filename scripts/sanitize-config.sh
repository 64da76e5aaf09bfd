# Sourced by scripts/test.sh (--sanitize, --sanitize-ci) and scripts/fuzz.sh: the one
# configuration of the AddressSanitizer + UndefinedBehaviorSanitizer build, so
# that the fuzz targets and the sanitized test suites share one build folder and one compile of
# the libraries (build-asan/ by default).
#
# With clang-14 and libFuzzer (scripts/setup-deps.sh installs them) everything is compiled with
# -fsanitize=fuzzer-no-link,address,undefined (the coverage instrumentation libFuzzer needs; the
# test suites do not mind it) and the fuzz targets are configured too (VERGENCE_FUZZ=ON);
# without them, with the default compiler and no fuzz targets.
#
# -DEIGEN_MALLOC_ALREADY_ALIGNED=1: with __SANITIZE_ADDRESS__ Eigen would switch to its own
# hand-aligned allocator, while Debian's prebuilt libceres allocates Eigen objects with plain
# malloc; a matrix allocated inside libceres and freed here would then be freed as if
# hand-aligned (a false heap-buffer-overflow in ceres::GradientChecker::ProbeResults' destructor,
# reprojection_error_test). glibc's malloc is 16-byte aligned, all Eigen needs for the types
# that cross the boundary (no AVX-sized fixed types are passed to or from Ceres or OpenCV), so
# both sides agree with this define. The native (-march) map kernels stay off (they take plain
# scalars; the normal build tests them), and so does the Python module: the system Python is not
# built with ASan (its runtime would have to be preloaded); its tests run in the normal build.

# vergence_asan_compiler: prints the C++ compiler of the sanitized build; returns 0 when it can
# also build libFuzzer targets.
vergence_asan_compiler() {
  local cxx=${FUZZ_CXX:-clang++-14} probe rc=1
  if command -v "$cxx" >/dev/null; then
    probe=$(mktemp -d)
    echo 'extern "C" int LLVMFuzzerTestOneInput(const unsigned char*, unsigned long) { return 0; }' \
      > "$probe/p.cc"
    "$cxx" -fsanitize=fuzzer,address,undefined "$probe/p.cc" -o "$probe/p" 2>"$probe/err" && rc=0
    [ $rc = 0 ] || head -3 "$probe/err" >&2
    rm -rf "$probe"
  fi
  if [ $rc = 0 ]; then echo "$cxx"; else echo "${CXX:-c++}"; fi
  return $rc
}

# vergence_configure_asan BUILD_DIR: configures (or reconfigures, unchanged) BUILD_DIR. Sets
# VERGENCE_ASAN_FUZZ=1 when the fuzz targets are part of it.
vergence_configure_asan() {
  local dir=$1 cxx sanitizers=address,undefined launcher=()
  VERGENCE_ASAN_FUZZ=0
  if cxx=$(vergence_asan_compiler); then
    VERGENCE_ASAN_FUZZ=1
    sanitizers=fuzzer-no-link,address,undefined
  fi
  command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  # -O2 (the suite's sanitized runs in reports/reliability.md, "Sanitizers", are of this
  # build). The level hardly matters for speed: Eigen-heavy code (the calibration's cost
  # functions, the bootstrap's refits) runs about 25 times slower than in the normal build at
  # -O1 and at -O2 alike (a loop of 18 x 18 products: ASan 2x, the fuzzer's coverage 1.6x, UBSan 7.5x, of
  # which its object-size, pointer-overflow and alignment checks about 3x each; all of them
  # 0.96 s at -O1, 0.93 s at -O2, against 0.036 s), so the tests' time limits are scaled
  # instead (VERGENCE_TEST_TIMEOUT_SCALE below).
  local flags="-O2 -g -fno-omit-frame-pointer -fsanitize=$sanitizers"
  flags+=" -fno-sanitize-recover=undefined -DEIGEN_MALLOC_ALREADY_ALIGNED=1"
  local fuzz=OFF
  [ "$VERGENCE_ASAN_FUZZ" = 1 ] && fuzz=ON
  cmake -S . -B "$dir" -DCMAKE_CXX_COMPILER="$(command -v "$cxx")" "${launcher[@]}" \
        -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$flags" \
        -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
        -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" \
        -DVERGENCE_FUZZ=$fuzz -DVERGENCE_BUILD_TESTS=ON -DVERGENCE_BUILD_BENCHMARKS=OFF \
        -DVERGENCE_PYTHON=OFF -DVERGENCE_NATIVE_KERNELS=OFF -DVERGENCE_TEST_TIMEOUT_SCALE=10 \
        >/dev/null
}

# What the sanitizer runtimes do on a report: stop, with a stack.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:detect_odr_violation=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
