# Compiler flags shared by every sens target built in this tree (not exported).
#
# -ffp-contract=off (no fused multiply-add contraction) is NOT here: it is a usage requirement of
# sens::core (core/CMakeLists.txt), so that every model, plugin and program built against sens,
# in the tree or from the installed package, gets it. Every exact backend must differentiate the
# same discrete map, and the step-size control must see bit-identical real parts in the double,
# complex, dual and hyper-dual runs; contraction that differs between two code paths would break
# that (under -march=native it broke `sens validate`; CUDA code is compiled with --fmad=false for
# the same reason).
# SENS_WERROR=ON (CI) turns every warning into an error.
add_library(sens_flags INTERFACE)
target_compile_options(sens_flags INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor>)
if(SENS_WERROR)
  target_compile_options(sens_flags INTERFACE $<$<COMPILE_LANGUAGE:CXX>:-Werror>)
endif()
if(SENS_NATIVE)
  target_compile_options(sens_flags INTERFACE $<$<COMPILE_LANGUAGE:CXX>:-march=native>)
endif()
if(SENS_SANITIZE)
  target_compile_options(sens_flags INTERFACE
    $<$<COMPILE_LANGUAGE:CXX>:-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined>)
  target_link_options(sens_flags INTERFACE -fsanitize=address,undefined)
endif()

# SENS_CPU_DISPATCH: function multiversioning of the hot host functions (config.hpp,
# SENS_HOST_CLONES). Needs x86-64, a compiler with target_clones on function templates and a
# loader with ifunc (glibc); pointless under SENS_NATIVE (the build targets the machine already).
set(SENS_CPU_DISPATCH_ACTIVE OFF)
if(SENS_CPU_DISPATCH AND NOT SENS_NATIVE AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  include(CheckCXXSourceCompiles)
  set(CMAKE_REQUIRED_FLAGS "-Werror")
  check_cxx_source_compiles([=[
    template <class T>
    __attribute__((target_clones("avx512f", "avx2", "default"))) inline T twice(T v) { return v + v; }
    int main(int argc, char**) { return twice<double>(argc) > 0.0 ? 0 : 1; }
  ]=] SENS_HAVE_TARGET_CLONES)
  unset(CMAKE_REQUIRED_FLAGS)
  if(SENS_HAVE_TARGET_CLONES)
    set(SENS_CPU_DISPATCH_ACTIVE ON)
  endif()
endif()
message(STATUS "sens: per-CPU copies of the hot functions (SENS_CPU_DISPATCH): ${SENS_CPU_DISPATCH_ACTIVE}")
