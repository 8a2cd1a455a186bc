# Cross-compiling texbake for Debian 12 arm64 on an x86-64 machine
# (scripts/arm64-check.sh): clang for aarch64-linux-gnu against an arm64
# Debian root made by mmdebstrap (its -dev packages and its libstdc++), the
# tests run under qemu-aarch64 with that root as the library prefix.
#   cmake -DCMAKE_TOOLCHAIN_FILE=cmake/aarch64-linux-gnu.cmake -DTEXBAKE_ARM64_ROOT=ROOT ...
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
if(NOT TEXBAKE_ARM64_ROOT)
  set(TEXBAKE_ARM64_ROOT "$ENV{TEXBAKE_ARM64_ROOT}")
endif()
if(NOT IS_DIRECTORY "${TEXBAKE_ARM64_ROOT}/usr/include")
  message(FATAL_ERROR "TEXBAKE_ARM64_ROOT (${TEXBAKE_ARM64_ROOT}) is not an arm64 Debian root: scripts/arm64-check.sh makes one")
endif()
# Passed on to try_compile projects, which read this file again.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES TEXBAKE_ARM64_ROOT)
set(CMAKE_SYSROOT "${TEXBAKE_ARM64_ROOT}")
set(CMAKE_C_COMPILER clang)
set(CMAKE_CXX_COMPILER clang++)
set(CMAKE_C_COMPILER_TARGET aarch64-linux-gnu)
set(CMAKE_CXX_COMPILER_TARGET aarch64-linux-gnu)
# The host's linker does not know aarch64; the cross binutils' does.
set(CMAKE_EXE_LINKER_FLAGS_INIT "-fuse-ld=/usr/bin/aarch64-linux-gnu-ld")
set(CMAKE_SHARED_LINKER_FLAGS_INIT "-fuse-ld=/usr/bin/aarch64-linux-gnu-ld")
set(CMAKE_MODULE_LINKER_FLAGS_INIT "-fuse-ld=/usr/bin/aarch64-linux-gnu-ld")
set(CMAKE_FIND_ROOT_PATH "${TEXBAKE_ARM64_ROOT}")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
set(ENV{PKG_CONFIG_SYSROOT_DIR} "${TEXBAKE_ARM64_ROOT}")
set(ENV{PKG_CONFIG_LIBDIR} "${TEXBAKE_ARM64_ROOT}/usr/lib/aarch64-linux-gnu/pkgconfig:${TEXBAKE_ARM64_ROOT}/usr/share/pkgconfig")
set(CMAKE_CROSSCOMPILING_EMULATOR /usr/bin/qemu-aarch64-static -L "${TEXBAKE_ARM64_ROOT}")
