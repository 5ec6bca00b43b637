cmake_minimum_required(VERSION 3.18)
project(snapff VERSION 0.1.0 LANGUAGES C)

# One file builds the C99 core (static, no heap, no globals), its tests and benchmark,
# and -- when driven by scikit-build-core -- the Python extension.
option(SNAPFF_TESTS "Build the C tests (CTest)" ON)
option(SNAPFF_BENCH "Build the C benchmark" ON)
option(SNAPFF_NATIVE "Tune for this machine's CPU (-march=native)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

set(SNAPFF_C_WARNINGS -Wall -Wextra -Wpedantic -Werror -Wconversion -Wdouble-promotion
    -Wshadow -Wstrict-prototypes)

set(SNAPFF_CORE_SOURCES core/src/status.c core/src/filter.c core/src/plant.c core/src/loop.c
  core/src/plan.c core/src/sampler.c core/src/feedforward.c)
add_library(snapff_core STATIC ${SNAPFF_CORE_SOURCES})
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

if(SKBUILD)
  enable_language(CXX)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
    OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT)
  find_package(nanobind CONFIG REQUIRED)
  nanobind_add_module(_core NB_STATIC bindings/core.cpp)
  target_link_libraries(_core PRIVATE snapff_core)
  set_target_properties(_core PROPERTIES CXX_STANDARD 17)
  install(TARGETS _core LIBRARY DESTINATION snapff)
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
    snapff_c_test(test_feedforward core/tests/test_feedforward.c snapff_core)
    snapff_c_test(test_ff_long core/tests/test_ff_long.c snapff_core)
    snapff_c_test(example_embed_feedforward examples/c/embed_feedforward.c snapff_core)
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
  endif()
endif()
