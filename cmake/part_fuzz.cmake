# cmake/part_fuzz.cmake -- libFuzzer harnesses (option SYMDYN_FUZZ, clang only,
# never in the default build).  See docs/fuzzing.md:
#
#   CC=clang cmake -S . -B build-fuzz -DSYMDYN_FUZZ=ON -DSYMDYN_WERROR=OFF
#   cmake --build build-fuzz -j2 --target fuzz_all
#   ./build-fuzz/fuzz_parse -dict=fuzz/parse.dict -max_total_time=300 \
#       build-fuzz/corpus/parse fuzz/corpus/parse
#
# The library itself is instrumented (coverage for libFuzzer, ASan, UBSan);
# everything that links it (CLI, tests) gets the sanitizer runtimes.

if(SYMDYN_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SYMDYN_FUZZ needs clang (configure with CC=clang)")
  endif()
  set(_fuzz_san -fsanitize=address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer -g)
  # Extra flags after the sanitizer ones, e.g. -fno-sanitize=pointer-overflow
  # to get past a known defect and fuzz deeper (docs/fuzzing.md).
  set(SYMDYN_FUZZ_EXTRA_FLAGS "" CACHE STRING "Extra compile flags of the fuzz build")
  separate_arguments(_fuzz_extra UNIX_COMMAND "${SYMDYN_FUZZ_EXTRA_FLAGS}")
  list(APPEND _fuzz_san ${_fuzz_extra})
  # The library sources are compiled in one object library per layer
  # (SYMDYN_LAYER_TARGETS), shared by the static and the shared library.
  foreach(t ${SYMDYN_LAYER_TARGETS})
    target_compile_options(${t} PRIVATE -fsanitize=fuzzer-no-link ${_fuzz_san})
  endforeach()
  target_link_options(symdyn INTERFACE -fsanitize=address,undefined)
  if(TARGET symdyn_shared)
    target_link_options(symdyn_shared PRIVATE -fsanitize=address,undefined)
  endif()

  set(_fuzz_harnesses parse model urdf roundtrip dh pipeline verify csv)
  add_custom_target(fuzz_all)
  foreach(h ${_fuzz_harnesses})
    add_executable(fuzz_${h} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_${h}.c)
    target_include_directories(fuzz_${h} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/fuzz)
    target_compile_options(fuzz_${h} PRIVATE -fsanitize=fuzzer ${_fuzz_san})
    target_link_options(fuzz_${h} PRIVATE -fsanitize=fuzzer ${_fuzz_san})
    target_link_libraries(fuzz_${h} PRIVATE symdyn symdyn_flags)
    add_dependencies(fuzz_all fuzz_${h})
    # A working corpus outside the source tree (libFuzzer writes into the
    # first corpus directory; the seeds in fuzz/corpus stay untouched).
    file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/corpus/${h})
  endforeach()
endif()
