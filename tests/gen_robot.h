/*
 * tests/gen_robot.h -- seeded random robots with generic geometry, as URDF
 * text, for the tests and the benchmark (issue 17).
 *
 * What a CAD exporter writes, not what a textbook draws: joint origins with
 * arbitrary rpy, joint axes off x/y/z (and some on them), rotated inertial
 * frames with full inertia tensors, revolute and (optionally) prismatic and
 * fixed joints, chains or branching trees.  Every number is a short decimal
 * (six decimals, as exporters print them), so the importer reads it as an
 * exact rational and the oracle (tests/oracle.c) reads the same value.
 *
 *   gen_robot_spec s = {seed, njoints, tree, flags};
 *   char *urdf = gen_robot_urdf(&s, &len);   ... free(urdf);
 *
 * - seed: any value; the same spec gives the same bytes on every platform
 *   (xorshift64, no libm, no locale: numbers are printed from integers).
 * - njoints: moving joints, 1 .. GEN_ROBOT_MAX_JOINTS (coordinates named
 *   j1, j2, ... in order).  Links are base, l1, l2, ...
 * - tree: 0 a serial chain; 1 a tree, each link's parent drawn among the
 *   links before it (several children per link).
 * - flags: GEN_ROBOT_PRISMATIC makes about one joint in five prismatic;
 *   GEN_ROBOT_FIXED adds a fixed joint with a massive link after about one
 *   moving joint in four (these links do not count in njoints).
 *
 * Returns a malloc'd NUL-terminated string (length in *len if len is not
 * NULL), or NULL for a bad spec or when out of memory.  Test code only:
 * not part of the library.
 *
 * Built with -DGEN_ROBOT_MAIN it is also the program `gen_robot SEED N
 * [tree] [prismatic] [fixed]`, which writes the URDF to stdout (for
 * `symdyn info` by hand and for docs/benchmarks.md).
 */
#ifndef SYMDYN_TESTS_GEN_ROBOT_H
#define SYMDYN_TESTS_GEN_ROBOT_H

#include <stddef.h>
#include <stdint.h>

#define GEN_ROBOT_MAX_JOINTS 128

enum { GEN_ROBOT_PRISMATIC = 1, GEN_ROBOT_FIXED = 2 };

typedef struct gen_robot_spec {
    uint64_t seed;
    int njoints;
    int tree;
    int flags;
} gen_robot_spec;

char *gen_robot_urdf(const gen_robot_spec *spec, size_t *len);

#endif
