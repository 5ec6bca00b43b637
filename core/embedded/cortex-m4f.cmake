# CMake toolchain file: Arm Cortex-M4F (single-precision FPU), bare metal, Debian's
# gcc-arm-none-eabi with newlib. Static libraries only: nothing is linked for the target here.
#
#   cmake -S . -B build/embedded -DCMAKE_TOOLCHAIN_FILE=core/embedded/cortex-m4f.cmake \
#         -DSNAPFF_EMBEDDED=ON
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_AR arm-none-eabi-ar)
set(CMAKE_RANLIB arm-none-eabi-ranlib)
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
set(CMAKE_C_FLAGS_INIT "-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
