# codegen.cmake -- tests of the generated C headers (src/codegen).
#
# At build time every examples/lecture/*.sdm and examples/arm3.sdm is turned
# into a header, in double (prefix = model name) and float (prefix
# NAME_f, --float), by the CLI (`symdyn c MODEL -o FILE [--float]
# [--prefix NAME]`) or, with SYMDYN_CODEGEN_TOOL=gen_header, by the small
# stand-in tests/codegen/gen_header.c.  Then, per header:
#   codegen_strict_<p>    object library: the header compiled with the strict
#                         flags of the contract (-std=c99 ... -pedantic -Werror)
#   codegen_clang_<p>     the same compile with clang, when clang exists
#   codegen_nm_<p>        the object references no malloc/free/printf/...
#   codegen_identities_<p> identities at 1000 random states, RK4 energy drift
#   codegen_same_<p>      a second generation is byte-identical
#   codegen_user_O2_<p>, codegen_user_O3_<p>
#                         ordinary user code calling every function
#                         (tests/codegen/user.c) compiles at -O2 and -O3
#                         with -Wall -Wextra -Werror
#   codegen_trig_<p>      (planar2, planar2_f) the header's sincos kernel
#                         within 3 ulp, libm's results beyond its range;
#                         codegen_trig_<p>_w, _wa: the --assume-wrapped
#                         kernel on [-2 pi, 2 pi] and its contract check
#                         outside (NaN; the user's NAME_ASSERT)
#   codegen_fd_status_{plain,fastmath}_<p>  (planar2, planar2_f) forward
#                         dynamics' failure semantics (tests/codegen/fd_status.c),
#                         also under -ffast-math
# and test_codegen_lecture (tests/test_codegen_lecture.c) checks the values
# against the lecture's reference results; examples/firmware is built and run.
# The real robots of examples/robots get the same checks plus
# codegen_robot_<p> (identities and the numeric oracle), see below.

# The test programs compiled at flags of their own (-O0 -g0, -O1 -g0: they
# check numbers, or the flow warnings of one level), whatever the build type,
# are the same objects in every build without sanitizers; the release preset
# sets SYMDYN_TEST_OWN_FLAGS=OFF and leaves them out, since the default
# preset runs them on headers that .ci/run checks are byte-identical.
option(SYMDYN_TEST_OWN_FLAGS
  "Build the header tests compiled at flags of their own (-O0/-O1, whatever the build type)" ON)
# Every header is generated twice and compared (codegen_same_<p>); the
# release and asan presets set SYMDYN_TEST_REGENERATE=OFF and generate once,
# since .ci/run compares each header they generate with the default
# preset's: a second generation by another build.
option(SYMDYN_TEST_REGENERATE "Generate every test header twice (codegen_same_<p>)" ON)
# Label same-in-every-build: a test whose command compiles with neither the
# build type's flags nor the sanitizers (codegen_clang_, codegen_user_), so
# only the default preset runs it.

set(SYMDYN_CODEGEN_TOOL "cli" CACHE STRING
  "generator of the test headers: cli (symdyn c) or gen_header (tests/codegen/gen_header.c)")

add_executable(symdyn_gen_header ${CMAKE_CURRENT_SOURCE_DIR}/tests/codegen/gen_header.c)
target_link_libraries(symdyn_gen_header PRIVATE symdyn symdyn_flags)

if(SYMDYN_CODEGEN_TOOL STREQUAL "cli" AND TARGET symdyn_cli)
  set(_cg_tool $<TARGET_FILE:symdyn_cli> c)
  set(_cg_tool_dep symdyn_cli)
else()
  set(_cg_tool $<TARGET_FILE:symdyn_gen_header>)
  set(_cg_tool_dep symdyn_gen_header)
endif()

set(_cg_dir ${CMAKE_CURRENT_BINARY_DIR}/codegen)
file(MAKE_DIRECTORY ${_cg_dir} ${_cg_dir}/again)
set(_cg_strict_flags -Wall -Wextra -Wconversion -Wdouble-promotion -Wshadow -pedantic -Werror)
find_program(SYMDYN_CLANG NAMES clang)
find_program(SYMDYN_NM NAMES nm)
find_program(SYMDYN_SH sh)

include(${CMAKE_CURRENT_SOURCE_DIR}/tests/lecture.cmake)
set(_cg_models ${SYMDYN_LECTURE_MODELS})
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/examples/arm3.sdm)
  list(APPEND _cg_models ${CMAKE_CURRENT_SOURCE_DIR}/examples/arm3.sdm)
endif()

set(_cg_headers "")
# symdyn_codegen_header(<model file> <prefix> <output> [--float])
function(_cg_generate model prefix output)
  file(RELATIVE_PATH _rel ${CMAKE_CURRENT_SOURCE_DIR} ${model})
  add_custom_command(OUTPUT ${output}
    COMMAND ${_cg_tool} ${_rel} -o ${output} --prefix ${prefix} ${ARGN}
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
    DEPENDS ${_cg_tool_dep} ${model}
    COMMENT "symdyn c ${_rel} (${prefix})" VERBATIM)
endfunction()

# The checks every generated header gets, for header prefix p of `model`
# (extra arguments: options of `symdyn c`, e.g. --float): generated twice
# (codegen_same_<p>: byte-identical), the strict compile as an object
# (codegen_strict_<p>, extra compile options in _cg_strict_extra), the
# same with clang (codegen_clang_<p>, unless _cg_no_clang) and the nm check
# (codegen_nm_<p>).
# Sets _h (the header) and _ut (its under_test.h folder) for the caller.
function(_cg_header_checks model p)
  set(_h ${_cg_dir}/${p}.h)
  _cg_generate(${model} ${p} ${_h} ${ARGN})
  # for the checks of other parts (tests/firmware.cmake): prefix|model|header|options
  string(REPLACE ";" " " _opts "${ARGN}")
  set_property(GLOBAL APPEND PROPERTY SYMDYN_CG_HEADERS "${p}|${model}|${_h}|${_opts}")
  if(SYMDYN_TEST_REGENERATE)
    _cg_generate(${model} ${p} ${_cg_dir}/again/${p}.h ${ARGN})
    add_test(NAME codegen_same_${p}
      COMMAND ${CMAKE_COMMAND} -E compare_files ${_h} ${_cg_dir}/again/${p}.h)
    set(_cg_headers ${_cg_headers} ${_h} ${_cg_dir}/again/${p}.h PARENT_SCOPE)
  else()
    set(_cg_headers ${_cg_headers} ${_h} PARENT_SCOPE)
  endif()

  set(_ut ${_cg_dir}/ut_${p})
  file(MAKE_DIRECTORY ${_ut})
  file(WRITE ${_ut}/under_test.h.tmp "#include \"${_h}\"\n#define PFX ${p}\n")
  configure_file(${_ut}/under_test.h.tmp ${_ut}/under_test.h COPYONLY)

  # the robots' strict compile is at -O1 -g0 whatever the build type, and
  # without the sanitizers: the same object in every build
  if(NOT _cg_strict_extra MATCHES "-O[0-9s]" OR (SYMDYN_TEST_OWN_FLAGS AND NOT SYMDYN_SANITIZE))
    add_library(codegen_strict_${p} OBJECT
      ${CMAKE_CURRENT_SOURCE_DIR}/tests/codegen/strict.c ${_h})
    target_include_directories(codegen_strict_${p} PRIVATE ${_ut})
    target_compile_options(codegen_strict_${p} PRIVATE ${_cg_strict_flags} ${_cg_strict_extra})
    set_target_properties(codegen_strict_${p} PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)

    if(SYMDYN_CLANG AND NOT CMAKE_C_COMPILER_ID MATCHES "Clang" AND NOT _cg_no_clang)
      add_test(NAME codegen_clang_${p}
        COMMAND ${SYMDYN_CLANG} -std=c99 ${_cg_strict_flags} -I${_ut}
          -c ${CMAKE_CURRENT_SOURCE_DIR}/tests/codegen/strict.c -o ${_cg_dir}/clang_${p}.o)
      set_tests_properties(codegen_clang_${p} PROPERTIES LABELS same-in-every-build)
    endif()
    if(SYMDYN_NM AND SYMDYN_SH)
      add_test(NAME codegen_nm_${p}
        COMMAND ${SYMDYN_SH} ${CMAKE_CURRENT_SOURCE_DIR}/tests/codegen/check_nm.sh ${SYMDYN_NM}
          $<TARGET_OBJECTS:codegen_strict_${p}>)
    endif()
  endif()
  # ordinary user code (tests/codegen/user.c) at -O2 and -O3 with -Werror:
  # gcc's flow warnings need the optimiser.  Compile only, so not repeated
  # in the sanitizer build.
  if(NOT SYMDYN_SANITIZE AND NOT _cg_no_user)
    foreach(_lvl 2 3)
      add_test(NAME codegen_user_O${_lvl}_${p}
        COMMAND ${CMAKE_C_COMPILER} -std=c99 -O${_lvl} -Wall -Wextra -Werror -I${_ut}
          -c ${CMAKE_CURRENT_SOURCE_DIR}/tests/codegen/user.c -o ${_cg_dir}/user_O${_lvl}_${p}.o)
      set_tests_properties(codegen_user_O${_lvl}_${p} PROPERTIES LABELS same-in-every-build)
    endforeach()
  endif()
  set(_h ${_h} PARENT_SCOPE)
  set(_ut ${_ut} PARENT_SCOPE)
endfunction()

# The derivatives of the dynamics (symdyn c --derivatives) of `model`,
# header prefix base `name`: the double and float headers get the checks of
# every header (codegen_strict_<name>_dv, ..._dv_f, ...; strict.c with
# CG_DERIVATIVES also instantiates the two functions) unless `strict` is
# OFF, and codegen_derivatives_<name> (tests/codegen/derivatives.c, at -O0:
# it checks numbers) compares the double one at 1000 random states with
# central differences of a long-double copy (tests/codegen/long_double.cmake).
function(_cg_derivative_checks model name strict)
  if(strict)
    set(_cg_strict_extra ${_cg_strict_extra} -DCG_DERIVATIVES)
    _cg_header_checks(${model} ${name}_dv_f --derivatives --float)
    _cg_header_checks(${model} ${name}_dv --derivatives)
    set(_hs ${_cg_headers})
  else()
    set(_h ${_cg_dir}/${name}_dv.h)
    set(_ut ${_cg_dir}/ut_${name}_dv)
    file(MAKE_DIRECTORY ${_ut})
    file(WRITE ${_ut}/under_test.h.tmp "#include \"${_h}\"\n#define PFX ${name}_dv\n")
    configure_file(${_ut}/under_test.h.tmp ${_ut}/under_test.h COPYONLY)
    _cg_generate(${model} ${name}_dv ${_h} --derivatives)
    set(_hs ${_cg_headers} ${_h})
  endif()
  if(NOT SYMDYN_TEST_OWN_FLAGS)
    set(_cg_headers ${_hs} PARENT_SCOPE)
    return()
  endif()
  set(_ld ${_cg_dir}/${name}_dv_ld.h)
  _cg_generate(${model} ${name}_dv_ld ${_ld}.raw --derivatives --libm-trig)
  add_custom_command(OUTPUT ${_ld}
    COMMAND ${CMAKE_COMMAND} -DIN=${_ld}.raw -DOUT=${_ld} -DPREFIX=${name}_dv_ld
      -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/codegen/long_double.cmake
    DEPENDS ${_ld}.raw ${CMAKE_CURRENT_SOURCE_DIR}/tests/codegen/long_double.cmake VERBATIM)
  file(WRITE ${_ut}/under_test_ld.h.tmp "#include \"${_ld}\"\n#define PFXLD ${name}_dv_ld\n")
  configure_file(${_ut}/under_test_ld.h.tmp ${_ut}/under_test_ld.h COPYONLY)
  add_executable(codegen_derivatives_${name}
    ${CMAKE_CURRENT_SOURCE_DIR}/tests/codegen/derivatives.c ${_h} ${_ld})
  target_include_directories(codegen_derivatives_${name} PRIVATE ${_ut}
    ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  target_compile_options(codegen_derivatives_${name} PRIVATE -O0 -g0)
  target_link_libraries(codegen_derivatives_${name} PRIVATE symdyn_flags m)
  add_test(NAME codegen_derivatives_${name} COMMAND codegen_derivatives_${name})
  set(_cg_headers ${_hs} ${_ld} PARENT_SCOPE)
endfunction()

set(_cg_strict_extra "")
foreach(model ${_cg_models})
  get_filename_component(_name ${model} NAME_WE)
  string(MAKE_C_IDENTIFIER "${_name}" _name)
  string(TOLOWER "${_name}" _name)
  foreach(prec double float)
    if(prec STREQUAL "float")
      set(_p ${_name}_f)
      set(_fl --float)
    else()
      set(_p ${_name})
      set(_fl "")
    endif()
    _cg_header_checks(${model} ${_p} ${_fl})
    add_executable(codegen_identities_${_p}
      ${CMAKE_CURRENT_SOURCE_DIR}/tests/codegen/identities.c ${_h})
    target_include_directories(codegen_identities_${_p} PRIVATE ${_ut}
      ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    target_link_libraries(codegen_identities_${_p} PRIVATE symdyn_flags m)
    add_dependencies(codegen_identities_${_p} codegen_strict_${_p})
    add_test(NAME codegen_identities_${_p} COMMAND codegen_identities_${_p})
    # the sin/cos kernel every header with angles carries: one model suffices
    if(_name STREQUAL "planar2")
      add_executable(codegen_trig_${_p} ${CMAKE_CURRENT_SOURCE_DIR}/tests/codegen/trig.c ${_h})
      target_include_directories(codegen_trig_${_p} PRIVATE ${_ut})
      target_compile_options(codegen_trig_${_p} PRIVATE -O2)
      target_link_libraries(codegen_trig_${_p} PRIVATE symdyn_flags m)
      add_dependencies(codegen_trig_${_p} codegen_strict_${_p})
      add_test(NAME codegen_trig_${_p} COMMAND codegen_trig_${_p})
      # the kernel of --assume-wrapped on [-2 pi, 2 pi], and its contract
      # check outside (NaN, or the user's NAME_ASSERT: _wa)
      foreach(_wv w wa)
        set(_wp ${_p}_${_wv})
        set(_wh ${_cg_dir}/${_wp}.h)
        _cg_generate(${model} ${_wp} ${_wh} ${_fl} --assume-wrapped)
        set(_cg_headers ${_cg_headers} ${_wh})
        set(_wa "")
        if(_wv STREQUAL "wa") # the user's assert (TRIG_ASSERT of trig.c)
          set(_wa "#define ${_wp}_ASSERT(c) TRIG_ASSERT(c)\n")
        endif()
        file(WRITE ${_cg_dir}/ut_${_wp}/under_test.h.tmp
          "${_wa}#include \"${_wh}\"\n#define PFX ${_wp}\n")
        configure_file(${_cg_dir}/ut_${_wp}/under_test.h.tmp ${_cg_dir}/ut_${_wp}/under_test.h COPYONLY)
        add_executable(codegen_trig_${_wp} ${CMAKE_CURRENT_SOURCE_DIR}/tests/codegen/trig.c ${_wh})
        target_include_directories(codegen_trig_${_wp} PRIVATE ${_cg_dir}/ut_${_wp})
        target_compile_definitions(codegen_trig_${_wp} PRIVATE TRIG_WRAPPED)
        if(_wv STREQUAL "wa")
          target_compile_definitions(codegen_trig_${_wp} PRIVATE TRIG_USER_ASSERT)
        endif()
        target_compile_options(codegen_trig_${_wp} PRIVATE -O2 -UNDEBUG)
        target_link_libraries(codegen_trig_${_wp} PRIVATE symdyn_flags m)
        add_test(NAME codegen_trig_${_wp} COMMAND codegen_trig_${_wp})
      endforeach()
      # forward_dynamics' failure semantics, also under -ffast-math
      foreach(_fm plain fastmath)
        add_executable(codegen_fd_status_${_fm}_${_p}
          ${CMAKE_CURRENT_SOURCE_DIR}/tests/codegen/fd_status.c ${_h})
        target_include_directories(codegen_fd_status_${_fm}_${_p} PRIVATE ${_ut}
          ${CMAKE_CURRENT_SOURCE_DIR}/tests)
        target_compile_options(codegen_fd_status_${_fm}_${_p} PRIVATE -O2)
        if(_fm STREQUAL "fastmath")
          target_compile_options(codegen_fd_status_${_fm}_${_p} PRIVATE -ffast-math)
        endif()
        target_link_libraries(codegen_fd_status_${_fm}_${_p} PRIVATE symdyn_flags m)
        add_dependencies(codegen_fd_status_${_fm}_${_p} codegen_strict_${_p})
        add_test(NAME codegen_fd_status_${_fm}_${_p} COMMAND codegen_fd_status_${_fm}_${_p})
      endforeach()
    endif()
  endforeach()
  _cg_derivative_checks(${model} ${_name} ON)
endforeach()

# The real robots of examples/robots (the users' main case), same contract:
# double and float headers from the CLI, prefix <name>_<ext> (panda.sdm and
# panda.urdf would otherwise collide).  Per header:
#   codegen_strict_<p>, codegen_clang_<p>, codegen_nm_<p>, codegen_same_<p>
#                         as above; the strict object at -O1 -g0, not the
#                         build type's flags: gcc's flow warnings need some
#                         optimisation, and a 7-DOF header takes 2-6 s at -O1
#   codegen_robot_<p>     tests/codegen/robot.c at 200 random states: the
#                         identities (forward(inverse) within a bound scaled
#                         by 1/lambda_min(M)) and M, tau, G, C qd against the
#                         numeric oracle of tests/oracle.c (1e-9 double,
#                         1e-4 float), compiled at -O0: it checks numbers,
#                         not warnings, and -O2 of a 700 kB header is slow
# _cg_oracle_program(<target> <source> <p> <rel>): the program <source>
# (tests/codegen/) on header <p> (_h, _ut of _cg_header_checks) of the robot
# file `rel`, linked with the numeric oracle, at flags of its own (-O0: it
# checks numbers); after the header's strict compile, whose errors read better
function(_cg_oracle_program target source p rel)
  add_executable(${target} ${CMAKE_CURRENT_SOURCE_DIR}/tests/codegen/${source} ${_h})
  target_include_directories(${target} PRIVATE ${_ut} ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  target_compile_definitions(${target} PRIVATE ROBOT_MODEL="${rel}")
  target_compile_options(${target} PRIVATE -O0 -g0)
  target_link_libraries(${target} PRIVATE codegen_robot_oracle symdyn_flags m)
  if(TARGET codegen_strict_${p})
    add_dependencies(${target} codegen_strict_${p})
  endif()
endfunction()
# codegen_robot_<p>: tests/codegen/robot.c on header <p> of the robot file `rel` (repo-relative)
function(_cg_robot_test p rel)
  # a program at flags of its own: the same in every build (SYMDYN_TEST_OWN_FLAGS)
  if(NOT SYMDYN_TEST_OWN_FLAGS)
    return()
  endif()
  _cg_oracle_program(codegen_robot_${p} robot.c ${p} ${rel})
  add_test(NAME codegen_robot_${p} COMMAND codegen_robot_${p}
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
endfunction()
set(_cg_robots puma560.sdm puma560_symbolic.sdm panda.sdm kuka_iiwa.urdf panda.urdf
  cartpole.urdf pendulum5.urdf)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tests/oracle.c)
  add_library(codegen_robot_oracle STATIC ${CMAKE_CURRENT_SOURCE_DIR}/tests/oracle.c)
  target_include_directories(codegen_robot_oracle PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(codegen_robot_oracle PUBLIC symdyn PRIVATE symdyn_flags)
endif()
set(_cg_strict_extra -O1 -g0)
foreach(_robot ${_cg_robots})
  set(model ${CMAKE_CURRENT_SOURCE_DIR}/examples/robots/${_robot})
  if(NOT EXISTS ${model} OR NOT TARGET codegen_robot_oracle)
    continue()
  endif()
  string(REPLACE "." "_" _name "${_robot}")
  string(MAKE_C_IDENTIFIER "${_name}" _name)
  string(TOLOWER "${_name}" _name)
  foreach(prec double float)
    if(prec STREQUAL "float")
      set(_p ${_name}_f)
      set(_fl --float)
    else()
      set(_p ${_name})
      set(_fl "")
    endif()
    _cg_header_checks(${model} ${_p} ${_fl})
    _cg_robot_test(${_p} examples/robots/${_robot})
  endforeach()
  # the strict compile of a 7-DOF derivatives header takes a minute: the
  # PUMA's stands for the robots
  if(_robot STREQUAL "puma560.sdm")
    _cg_derivative_checks(${model} ${_name} ON)
  else()
    _cg_derivative_checks(${model} ${_name} OFF)
  endif()
endforeach()
# The inline budget (symdyn c --max-inline-ops N, sd_codegen_opts.max_inline_ops):
#   codegen_*_kuka_iiwa_urdf_s[_f]  the iiwa's headers with every function over
#                         the budget (temporaries as reused variables): the
#                         checks of every header, the oracle (robot.c) and,
#                         for the float one, the firmware sizes
#   codegen_same_values_kuka_iiwa_urdf  tests/codegen/same_values.c: both forms
#                         of the double header give the same bits at 200
#                         random states
#   codegen_*_humanoid32_urdf  the 32-joint tree of examples/robots/large, over
#                         the default budget: strict, clang, nm, byte-identical
#                         regeneration and the oracle at 200 states, all at -O0
#                         (gcc -O1 of its 1.2 MB takes half a minute); the float
#                         header its strict compile only
set(_iiwa ${CMAKE_CURRENT_SOURCE_DIR}/examples/robots/kuka_iiwa.urdf)
if(TARGET codegen_robot_oracle AND EXISTS ${_iiwa})
  foreach(_sfx s s_f)
    set(_fl --max-inline-ops 1)
    if(_sfx STREQUAL "s_f")
      list(APPEND _fl --float)
    endif()
    set(_p kuka_iiwa_urdf_${_sfx})
    _cg_header_checks(${_iiwa} ${_p} ${_fl})
    _cg_robot_test(${_p} examples/robots/kuka_iiwa.urdf)
  endforeach()
  set(_sv ${_cg_dir}/ut_same_values)
  file(MAKE_DIRECTORY ${_sv})
  file(WRITE ${_sv}/under_test.h.tmp "#include \"${_cg_dir}/kuka_iiwa_urdf_s.h\"\n"
    "#include \"${_cg_dir}/kuka_iiwa_urdf.h\"\n#define PFX kuka_iiwa_urdf_s\n#define PFX_REF kuka_iiwa_urdf\n")
  configure_file(${_sv}/under_test.h.tmp ${_sv}/under_test.h COPYONLY)
  add_executable(codegen_same_values_kuka_iiwa_urdf ${CMAKE_CURRENT_SOURCE_DIR}/tests/codegen/same_values.c
    ${_cg_dir}/kuka_iiwa_urdf_s.h ${_cg_dir}/kuka_iiwa_urdf.h)
  target_include_directories(codegen_same_values_kuka_iiwa_urdf PRIVATE ${_sv} ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  target_compile_options(codegen_same_values_kuka_iiwa_urdf PRIVATE -O0 -g0)
  target_link_libraries(codegen_same_values_kuka_iiwa_urdf PRIVATE symdyn_flags m)
  add_test(NAME codegen_same_values_kuka_iiwa_urdf COMMAND codegen_same_values_kuka_iiwa_urdf)
endif()
# (not in the sanitizer build: generating the humanoid there takes 14 s of CPU
# a header; the iiwa's _s headers run the same code under the sanitizers; and
# not in the release build: its compiles are at flags of their own, the same
# in every build, SYMDYN_TEST_OWN_FLAGS)
set(_hum ${CMAKE_CURRENT_SOURCE_DIR}/examples/robots/large/humanoid32.urdf)
if(TARGET codegen_robot_oracle AND EXISTS ${_hum} AND NOT SYMDYN_SANITIZE AND SYMDYN_TEST_OWN_FLAGS)
  set(_cg_strict_extra -O0 -g0)
  set(_cg_no_user 1)
  set(_p humanoid32_urdf)
  _cg_header_checks(${_hum} ${_p})
  _cg_robot_test(${_p} examples/robots/large/humanoid32.urdf)
  # the float header: not registered for the firmware sizes (arm gcc -O2 of it
  # takes minutes), compiled strictly here
  set(_hf ${_cg_dir}/${_p}_f.h)
  _cg_generate(${_hum} ${_p}_f ${_hf} --float)
  set(_cg_headers ${_cg_headers} ${_hf})
  file(MAKE_DIRECTORY ${_cg_dir}/ut_${_p}_f)
  file(WRITE ${_cg_dir}/ut_${_p}_f/under_test.h.tmp "#include \"${_hf}\"\n#define PFX ${_p}_f\n")
  configure_file(${_cg_dir}/ut_${_p}_f/under_test.h.tmp ${_cg_dir}/ut_${_p}_f/under_test.h COPYONLY)
  add_library(codegen_strict_${_p}_f OBJECT ${CMAKE_CURRENT_SOURCE_DIR}/tests/codegen/strict.c ${_hf})
  target_include_directories(codegen_strict_${_p}_f PRIVATE ${_cg_dir}/ut_${_p}_f)
  target_compile_options(codegen_strict_${_p}_f PRIVATE ${_cg_strict_flags} -O0 -g0)
  set_target_properties(codegen_strict_${_p}_f PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)
  set(_cg_strict_extra "")
  set(_cg_no_user "")
endif()
# Generated trees (tests/gen_robot.h, seed 3; the benchmark's tree rows), the
# URDF written at build time by gen_robot:
#   codegen_*_gen_tree64  the 64-joint tree at the default budget (inverse
#                         dynamics, G, T and U over it, so in body order,
#                         codegen_order.c; forward_dynamics factored leaves
#                         first): strict, nm, regeneration and the oracle at
#                         200 states, all at -O0 as the humanoid's; no clang
#                         compile (16 s for its 4 MB: the humanoid's and the
#                         12-joint tree's cover the same code), not in the
#                         sanitizer build (7 s of CPU a generation there is a
#                         minute)
#   codegen_*_gen_tree12_s  a 12-joint tree with every function over the
#                         budget (--max-inline-ops 1): the same checks, also
#                         under the sanitizers
function(_cg_gen_tree njoints out)
  add_custom_command(OUTPUT ${out}
    COMMAND ${SYMDYN_SH} -c "\"$0\" 3 $1 tree > \"$2\"" $<TARGET_FILE:gen_robot> ${njoints} ${out}
    DEPENDS gen_robot COMMENT "gen_robot 3 ${njoints} tree" VERBATIM)
endfunction()
if(TARGET codegen_robot_oracle AND SYMDYN_SH)
  set(_cg_strict_extra -O0 -g0)
  set(_cg_no_user 1)
  foreach(_nt 64 12)
    if(_nt STREQUAL "64" AND SYMDYN_SANITIZE)
      continue()
    endif()
    set(_tree ${_cg_dir}/gen_tree${_nt}.urdf)
    _cg_gen_tree(${_nt} ${_tree})
    if(_nt STREQUAL "64")
      set(_p gen_tree64)
      set(_cg_no_clang 1)
      _cg_header_checks(${_tree} ${_p})
      set(_cg_no_clang "")
    else()
      set(_p gen_tree${_nt}_s)
      _cg_header_checks(${_tree} ${_p} --max-inline-ops 1)
    endif()
    _cg_robot_test(${_p} ${_tree})
  endforeach()
  set(_cg_strict_extra "")
  set(_cg_no_user "")
endif()
# The optional kinematics and regressor functions (`symdyn c --kinematics
# --regressor`, the PUMA with --frames of all six links): per model a header
# <p>_kr, the checks of _cg_header_checks (strict and clang compiles, nm,
# byte-identical regeneration, user code at -O2/-O3 but for the robots), and
# tests/codegen/kinreg.c at 50 random states, compiled at -O0 (it checks
# numbers):
#   codegen_kinematics_<p>  every emitted frame: pose against the oracle's
#                           forward kinematics (robots it knows) and the
#                           library's kinematics, J and Jdot qd against
#                           central differences of the compiled pose and J
#   codegen_regressor_<p>   Y pi + tau0 and Yb beta + tau0 against the
#                           header's inverse_dynamics, 1e-9 relative
# and the float header of planar2 gets the compile checks.
set(_cg_kr_models ${_cg_models})
foreach(_robot puma560.sdm puma560_symbolic.sdm panda.sdm kuka_iiwa.urdf cartpole.urdf pendulum5.urdf)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/examples/robots/${_robot})
    list(APPEND _cg_kr_models ${CMAKE_CURRENT_SOURCE_DIR}/examples/robots/${_robot})
  endif()
endforeach()
if(TARGET codegen_robot_oracle)
  foreach(model ${_cg_kr_models})
    get_filename_component(_name ${model} NAME)
    string(REPLACE "." "_" _name "${_name}")
    string(MAKE_C_IDENTIFIER "${_name}" _name)
    string(TOLOWER "${_name}" _name)
    set(_p ${_name}_kr)
    file(RELATIVE_PATH _rel ${CMAKE_CURRENT_SOURCE_DIR} ${model})
    # a robot's header with the regressor takes about a minute at -O3: its
    # strict compile at -O1 gives gcc's flow warnings, the user tests of the
    # robots' default headers the rest
    if(_rel MATCHES "^examples/robots/")
      set(_cg_strict_extra -O1 -g0)
      set(_cg_no_user 1)
    else()
      set(_cg_strict_extra "")
      set(_cg_no_user "")
    endif()
    if(_rel STREQUAL "examples/robots/puma560.sdm")
      set(_kr_frames --frames link1,link2,link3,link4,link5,link6)
    else()
      set(_kr_frames --kinematics)
    endif()
    _cg_header_checks(${model} ${_p} ${_kr_frames} --regressor)
    if(NOT SYMDYN_TEST_OWN_FLAGS)
      continue()
    endif()
    _cg_oracle_program(codegen_kinreg_${_p} kinreg.c ${_p} ${_rel})
    add_test(NAME codegen_kinematics_${_p} COMMAND codegen_kinreg_${_p} kin
      WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
    add_test(NAME codegen_regressor_${_p} COMMAND codegen_kinreg_${_p} reg
      WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  endforeach()
  set(_cg_strict_extra "")
  set(_cg_no_user "")
  _cg_header_checks(${CMAKE_CURRENT_SOURCE_DIR}/examples/lecture/planar2.sdm planar2_f_kr
    --float --kinematics --regressor)
endif()

add_custom_target(codegen_headers ALL DEPENDS ${_cg_headers})

# the lecture reference values (tests/test_codegen_lecture.c, globbed as a test)
if(TARGET test_codegen_lecture)
  target_include_directories(test_codegen_lecture PRIVATE ${_cg_dir})
  add_dependencies(test_codegen_lecture codegen_headers)
endif()

# examples/firmware: a simulation loop as a firmware user writes it
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/examples/firmware/main.c)
  set(_fw_h ${_cg_dir}/firmware/robot_dynamics.h)
  file(MAKE_DIRECTORY ${_cg_dir}/firmware)
  _cg_generate(${CMAKE_CURRENT_SOURCE_DIR}/examples/firmware/arm.sdm robot ${_fw_h} --float)
  add_executable(codegen_firmware_example ${CMAKE_CURRENT_SOURCE_DIR}/examples/firmware/main.c
    ${_fw_h})
  target_include_directories(codegen_firmware_example PRIVATE ${_cg_dir}/firmware)
  target_compile_options(codegen_firmware_example PRIVATE ${_cg_strict_flags})
  set_target_properties(codegen_firmware_example PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)
  target_link_libraries(codegen_firmware_example PRIVATE m)
  add_test(NAME codegen_firmware_example COMMAND codegen_firmware_example)
endif()

