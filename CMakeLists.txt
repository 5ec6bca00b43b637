cmake_minimum_required(VERSION 3.18)
project(snapff VERSION 0.1.0 LANGUAGES C)

# One file builds the C99 core (static, no heap, no globals), its tests and benchmark,
# and -- when driven by scikit-build-core -- the Python extension.
option(SNAPFF_TESTS "Build the C tests (CTest)" ON)
option(SNAPFF_BENCH "Build the C benchmark" ON)
option(SNAPFF_NATIVE "Tune for this machine's CPU (-march=native)" OFF)
option(SNAPFF_FUZZ "Build the libFuzzer targets (clang; scripts/fuzz.sh runs them)" OFF)
option(SNAPFF_EMBEDDED "Build only the core's static libraries, double and single precision, \
for a cross compiler (core/embedded/build.sh)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

set(SNAPFF_C_WARNINGS -Wall -Wextra -Wpedantic -Werror -Wconversion -Wdouble-promotion
    -Wshadow -Wstrict-prototypes)

set(SNAPFF_CORE_SOURCES core/src/status.c core/src/filter.c core/src/plant.c core/src/loop.c
  core/src/plan.c core/src/plan_from.c core/src/least_time.c core/src/sampler.c core/src/feedforward.c)
# the seeded sensor noise (noise.c) is the simulations', not a controller's: beside the
# per-sample set the embedded build checks
add_library(snapff_core STATIC ${SNAPFF_CORE_SOURCES} core/src/noise.c)
target_include_directories(snapff_core PUBLIC core/include)
set_target_properties(snapff_core PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
  C_EXTENSIONS OFF POSITION_INDEPENDENT_CODE ON)
# -ffp-contract=off: no fused multiply-add behind our back, so that the step, block and
# batch paths stay bit-identical on every compiler and target.
target_compile_options(snapff_core PRIVATE ${SNAPFF_C_WARNINGS} -O3 -ffp-contract=off)
if(SNAPFF_NATIVE)
  target_compile_options(snapff_core PRIVATE -march=native)
endif()
find_library(MATH_LIBRARY m)
if(MATH_LIBRARY)
  target_link_libraries(snapff_core PUBLIC ${MATH_LIBRARY})
endif()
# The design library (design.h): the feedback design, margins, closed-loop poles and the
# metrics of a run, shared by the Python package and the page. Set-up and analysis code in
# double precision, not a controller's per-sample set: its own target, outside the embedded
# build.
set(SNAPFF_DESIGN_SOURCES core/src/design.c core/src/eig.c)
if(NOT SNAPFF_EMBEDDED)
  add_library(snapff_design STATIC ${SNAPFF_DESIGN_SOURCES})
  target_link_libraries(snapff_design PUBLIC snapff_core)
  set_target_properties(snapff_design PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
    C_EXTENSIONS OFF POSITION_INDEPENDENT_CODE ON)
  target_compile_options(snapff_design PRIVATE ${SNAPFF_C_WARNINGS} -O2 -ffp-contract=off)
endif()

# The fuzz targets' names: core/fuzz/fuzz_NAME.c, corpus in core/fuzz/corpus/NAME/, the
# reproducers of findings in core/fuzz/findings/NAME/.
set(SNAPFF_FUZZ_TARGETS plan sampler ff sos loop)
# Findings not fixed yet (core/fuzz/findings/README.md): their replay under SNAPFF_FUZZ_WIDE is
# a CTest test marked DISABLED until the fix lands; then drop the name here.
# plan/slow-ratio and plan/slow-ratio-1e7 are fixed by the bounded planner search and replay as tests
set(SNAPFF_OPEN_FINDINGS) # none open
set(SNAPFF_FUZZ_FLAGS -O1 -g -ffp-contract=off -fno-omit-frame-pointer
  -fno-sanitize-recover=undefined)

if(SNAPFF_EMBEDDED)
  # The toolchain file (core/embedded/cortex-m4f.cmake) sets the CPU flags; -fstack-usage
  # writes each function's stack use next to its object.
  foreach(variant double single)
    add_library(snapff_core_m4f_${variant} STATIC ${SNAPFF_CORE_SOURCES})
    target_include_directories(snapff_core_m4f_${variant} PUBLIC core/include)
    set_target_properties(snapff_core_m4f_${variant} PROPERTIES C_STANDARD 99
      C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
    target_compile_options(snapff_core_m4f_${variant} PRIVATE ${SNAPFF_C_WARNINGS} -O2
      -ffp-contract=off -ffunction-sections -fdata-sections -fstack-usage -g)
  endforeach()
  target_compile_definitions(snapff_core_m4f_single PRIVATE SF_SINGLE_PRECISION)
elseif(SNAPFF_FUZZ)
  # libFuzzer with ASan and UBSan, the core compiled with them (and the fuzzer's coverage).
  add_library(snapff_core_fuzz OBJECT ${SNAPFF_CORE_SOURCES})
  target_include_directories(snapff_core_fuzz PUBLIC core/include)
  set_target_properties(snapff_core_fuzz PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)
  target_compile_options(snapff_core_fuzz PRIVATE ${SNAPFF_C_WARNINGS} ${SNAPFF_FUZZ_FLAGS}
    -fsanitize=fuzzer-no-link,address,undefined)
  foreach(t ${SNAPFF_FUZZ_TARGETS})
    add_executable(fuzz_${t} core/fuzz/fuzz_${t}.c $<TARGET_OBJECTS:snapff_core_fuzz>)
    target_include_directories(fuzz_${t} PRIVATE core/include)
    set_target_properties(fuzz_${t} PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)
    target_compile_options(fuzz_${t} PRIVATE ${SNAPFF_C_WARNINGS} ${SNAPFF_FUZZ_FLAGS}
      -fsanitize=fuzzer,address,undefined)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer,address,undefined)
    if(MATH_LIBRARY)
      target_link_libraries(fuzz_${t} PRIVATE ${MATH_LIBRARY})
    endif()
  endforeach()
elseif(SKBUILD)
  enable_language(CXX)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
    OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT)
  find_package(nanobind CONFIG REQUIRED)
  nanobind_add_module(_core NB_STATIC bindings/core.cpp bindings/planner.cpp bindings/table.cpp
    bindings/design.cpp)
  target_include_directories(_core PRIVATE web)  # page_limits.h: the page's capacities, exported
  target_link_libraries(_core PRIVATE snapff_design snapff_core)
  set_target_properties(_core PROPERTIES CXX_STANDARD 17)
  install(TARGETS _core LIBRARY DESTINATION snapff)
  # The page of `snapff page`: the core compiled to WebAssembly and uPlot from the npm registry,
  # shipped in snapff/web/ beside the page's own sources (web/build.sh; without the toolchain it
  # writes UNAVAILABLE with the reason instead, and the package builds without the page).
  set(SNAPFF_WEB_OUT ${CMAKE_BINARY_DIR}/web)
  add_custom_target(snapff_web ALL COMMAND ${CMAKE_SOURCE_DIR}/web/build.sh ${SNAPFF_WEB_OUT}
    COMMENT "snapff page: WebAssembly of the core, and uPlot (web/build.sh)" VERBATIM)
  install(DIRECTORY ${SNAPFF_WEB_OUT}/ DESTINATION snapff/web)
else()
  if(SNAPFF_TESTS)
    enable_testing()
    # Extra arguments go to the test's command line: the tests that compare with reference
    # vectors (written by vectors/generate.py) get the folder.
    function(snapff_c_test name source lib)
      add_executable(${name} ${source})
      target_link_libraries(${name} PRIVATE ${lib})
      set_target_properties(${name} PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)
      target_compile_options(${name} PRIVATE ${SNAPFF_C_WARNINGS} -ffp-contract=off)
      add_test(NAME ${name} COMMAND ${name} ${ARGN})
    endfunction()
    set(SNAPFF_VECTORS ${CMAKE_SOURCE_DIR}/vectors)
    snapff_c_test(test_core core/tests/test_core.c snapff_core ${SNAPFF_VECTORS})
    snapff_c_test(test_plan core/tests/test_plan.c snapff_core ${SNAPFF_VECTORS})
    snapff_c_test(test_plan_from core/tests/test_plan_from.c snapff_core)
    snapff_c_test(test_feedforward core/tests/test_feedforward.c snapff_core)
    snapff_c_test(test_ff_long core/tests/test_ff_long.c snapff_core)
    snapff_c_test(test_design core/tests/test_design.c snapff_design)
    snapff_c_test(example_embed_feedforward examples/c/embed_feedforward.c snapff_core)
    snapff_c_test(example_retarget examples/c/retarget.c snapff_core)
    # the LinuxCNC component's per-period function, without HAL (linuxcnc/snapff_hal.c)
    snapff_c_test(test_snapff_hal linuxcnc/test_snapff_hal.c snapff_core)
    target_sources(test_snapff_hal PRIVATE linuxcnc/snapff_hal.c)
    target_include_directories(test_snapff_hal PRIVATE linuxcnc core/tests)
    # Variants of the core, under the same warnings: the plain-C kernels (what a compiler
    # without GNU vectors gets; the C tests run on them too), and SF_SINGLE_PRECISION (float,
    # for single-precision FPUs such as the Cortex-M4F's; compiled only, its numbers are not
    # held to the double tests).
    function(snapff_core_variant name kind definition)
      add_library(${name} ${kind} ${SNAPFF_CORE_SOURCES})
      target_include_directories(${name} PUBLIC core/include)
      set_target_properties(${name} PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)
      target_compile_definitions(${name} PRIVATE ${definition})
      target_compile_options(${name} PRIVATE ${SNAPFF_C_WARNINGS} -O2 -ffp-contract=off)
      if(MATH_LIBRARY)
        target_link_libraries(${name} PUBLIC ${MATH_LIBRARY})
      endif()
    endfunction()
    snapff_core_variant(snapff_core_plain STATIC SF_NO_VECTOR_EXT)
    snapff_core_variant(snapff_core_single OBJECT SF_SINGLE_PRECISION)
    snapff_c_test(test_core_plain core/tests/test_core.c snapff_core_plain ${SNAPFF_VECTORS})
    # the 32-bit targets' conversions (internal.h, SF__NARROW) on this host: the Fig. 8 filter's
    # exact tests and the closed forms hold on them as on the direct ones
    snapff_core_variant(snapff_core_narrow STATIC SF_NARROW_CONVERSIONS)
    snapff_c_test(test_feedforward_narrow core/tests/test_feedforward.c snapff_core_narrow)
    snapff_c_test(test_core_narrow core/tests/test_core.c snapff_core_narrow ${SNAPFF_VECTORS})
    # SF_SINGLE_PRECISION against the double build on the paper's move: single_reference
    # (double) writes the reference, test_single_precision (float) compares.
    set(single_ref ${CMAKE_CURRENT_BINARY_DIR}/single_reference.txt)
    snapff_c_test(single_reference core/tests/single_reference.c snapff_core ${single_ref})
    snapff_c_test(test_single_precision core/tests/test_single_precision.c snapff_core_single
      ${single_ref})
    target_compile_definitions(test_single_precision PRIVATE SF_SINGLE_PRECISION)
    set_tests_properties(single_reference PROPERTIES FIXTURES_SETUP single_ref)
    set_tests_properties(test_single_precision PROPERTIES FIXTURES_REQUIRED single_ref)
    # The core under the other compiler's reading of the same warnings, where the build's is
    # GCC: clang also warns where a float is promoted by assignment (-Wdouble-promotion),
    # which GCC does not; compiled in double and single precision, objects discarded.
    find_program(SNAPFF_CLANG clang)
    if(SNAPFF_CLANG AND NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
      list(TRANSFORM SNAPFF_CORE_SOURCES PREPEND ${CMAKE_SOURCE_DIR}/ OUTPUT_VARIABLE core_paths)
      add_test(NAME core_clang_double COMMAND ${SNAPFF_CLANG} -std=c99 -O2 ${SNAPFF_C_WARNINGS}
        -I${CMAKE_SOURCE_DIR}/core/include -fsyntax-only ${core_paths})
      add_test(NAME core_clang_single COMMAND ${SNAPFF_CLANG} -std=c99 -O2 ${SNAPFF_C_WARNINGS}
        -DSF_SINGLE_PRECISION -I${CMAKE_SOURCE_DIR}/core/include -fsyntax-only ${core_paths})
    endif()

    # The fuzz targets' inputs replayed without libFuzzer (core/fuzz/replay.c), under ASan and
    # UBSan where this compiler has them: the committed corpus and every finding's
    # reproducer, in the default (restricted) mode; and each finding alone with the
    # restrictions lifted (SNAPFF_FUZZ_WIDE=1), DISABLED while it is open.
    include(CheckCSourceCompiles)
    set(CMAKE_REQUIRED_FLAGS "-fsanitize=address,undefined")
    set(CMAKE_REQUIRED_LINK_OPTIONS "-fsanitize=address,undefined")
    check_c_source_compiles("int main(void) { return 0; }" SNAPFF_HAVE_SANITIZERS)
    unset(CMAKE_REQUIRED_FLAGS)
    unset(CMAKE_REQUIRED_LINK_OPTIONS)
    set(replay_sanitize)
    if(SNAPFF_HAVE_SANITIZERS)
      set(replay_sanitize -fsanitize=address,undefined)
    endif()
    add_library(snapff_core_replay OBJECT ${SNAPFF_CORE_SOURCES})
    target_include_directories(snapff_core_replay PUBLIC core/include)
    set_target_properties(snapff_core_replay PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)
    # GCC at -O1 with the sanitizers warns that plan.c's solve() may pass `pre` uninitialised
    # (2nd order, where take() reads none of it): a false positive, silenced for this build.
    target_compile_options(snapff_core_replay PRIVATE ${SNAPFF_C_WARNINGS} ${SNAPFF_FUZZ_FLAGS}
      ${replay_sanitize} $<$<C_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
    foreach(t ${SNAPFF_FUZZ_TARGETS})
      add_executable(replay_${t} core/fuzz/replay.c core/fuzz/fuzz_${t}.c
        $<TARGET_OBJECTS:snapff_core_replay>)
      target_include_directories(replay_${t} PRIVATE core/include)
      set_target_properties(replay_${t} PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)
      target_compile_options(replay_${t} PRIVATE ${SNAPFF_C_WARNINGS} ${SNAPFF_FUZZ_FLAGS}
        ${replay_sanitize})
      target_link_options(replay_${t} PRIVATE ${replay_sanitize})
      if(MATH_LIBRARY)
        target_link_libraries(replay_${t} PRIVATE ${MATH_LIBRARY})
      endif()
      file(GLOB corpus CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/core/fuzz/corpus/${t}/*)
      file(GLOB findings CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/core/fuzz/findings/${t}/*)
      add_test(NAME fuzz_replay_${t} COMMAND replay_${t} ${corpus} ${findings})
      foreach(f ${findings})
        get_filename_component(name ${f} NAME)
        add_test(NAME finding_${t}_${name} COMMAND replay_${t} ${f})
        set(env SNAPFF_FUZZ_WIDE=1)
        if(name MATCHES "^slow-ratio")
          # not hangs: held to 1 ms of CPU (they take 2-9 ms in this ASan build; the common
          # case tens of microseconds)
          list(APPEND env SNAPFF_FUZZ_CPU_LIMIT=0.001)
        endif()
        set_tests_properties(finding_${t}_${name} PROPERTIES ENVIRONMENT "${env}")
        if("${t}/${name}" IN_LIST SNAPFF_OPEN_FINDINGS)
          set_tests_properties(finding_${t}_${name} PROPERTIES DISABLED TRUE)
        endif()
      endforeach()
    endforeach()
  endif()
  if(SNAPFF_BENCH)
    foreach(bench bench_loop bench_plan)
      add_executable(${bench} core/bench/${bench}.c)
      target_link_libraries(${bench} PRIVATE snapff_core)
      set_target_properties(${bench} PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)
      # clock_gettime is POSIX, not C99: the benchmarks (not the core) ask for it.
      target_compile_definitions(${bench} PRIVATE _POSIX_C_SOURCE=199309L)
      target_compile_options(${bench} PRIVATE ${SNAPFF_C_WARNINGS} -O2)
    endforeach()
    # The real-time cost of one controller cycle (make bench: timed, and counted by callgrind).
    add_executable(bench_rt core/bench/bench_rt.c)
    target_link_libraries(bench_rt PRIVATE snapff_core)
    set_target_properties(bench_rt PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)
    target_compile_definitions(bench_rt PRIVATE _POSIX_C_SOURCE=199309L)
    target_compile_options(bench_rt PRIVATE ${SNAPFF_C_WARNINGS} -O2 -g)
  endif()
endif()
