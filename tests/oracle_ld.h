/*
 * tests/oracle_ld.h -- the numeric oracle of tests/oracle.c (Featherstone's
 * RNEA and CRBA) in long double, for tests/codegen/numerics.c.
 *
 * The same source compiled a second time (tests/oracle_ld.c) with every
 * `double` read as `long double` and its external names renamed
 * or_* -> or_ld_*, so a test can hold a reference about 2^11 times finer
 * than the double headers it judges, from code that shares nothing with
 * the generated one.  Done by macros rather than by a typedef in oracle.c
 * so that oracle.c stays exactly the file the double tests use.
 * Every declaration of oracle.h is available with the or_ld_ prefix and
 * long double where oracle.h says double.
 */
#ifndef SYMDYN_TESTS_ORACLE_LD_H
#define SYMDYN_TESTS_ORACLE_LD_H

#ifdef SYMDYN_TESTS_ORACLE_H
#error "oracle_ld.h and oracle.h cannot be used in the same translation unit"
#endif

#include <stddef.h>

#define or_pose or_ld_pose
#define or_body or_ld_body
#define or_robot or_ld_robot
#define or_pose_identity or_ld_pose_identity
#define or_pose_mul or_ld_pose_mul
#define or_pose_rot or_ld_pose_rot
#define or_pose_rotx or_ld_pose_rotx
#define or_pose_roty or_ld_pose_roty
#define or_pose_rotz or_ld_pose_rotz
#define or_pose_trans or_ld_pose_trans
#define or_pose_then or_ld_pose_then
#define or_robot_init or_ld_robot_init
#define or_robot_add or_ld_robot_add
#define or_robot_add_dh or_ld_robot_add_dh
#define or_robot_from_urdf or_ld_robot_from_urdf
#define or_rnea or_ld_rnea
#define or_crba or_ld_crba
#define or_friction or_ld_friction
#define or_fk or_ld_fk
#define or_robot_puma560 or_ld_robot_puma560
#define or_robot_panda or_ld_robot_panda

#define double long double
#include "oracle.h"
#undef double

/* the DH tables' pi/2 twists in long double too */
#undef OR_PI
#define OR_PI 3.14159265358979323846264338327950288L

#endif
