/* tests/codegen/robot_oracle.h -- what the programs that check a robot's
 * generated header against the numeric oracle share (robot.c, kinreg.c):
 * the pseudo-random states and the oracle of a model file.  Included once
 * per program; static functions. */
#ifndef SYMDYN_TESTS_CODEGEN_ROBOT_ORACLE_H
#define SYMDYN_TESTS_CODEGEN_ROBOT_ORACLE_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "oracle.h"
#include "test.h"

/* the state of test_rng_uniform(&rng_state, lo, hi) in the programs */
static uint64_t rng_state = 0x2545F4914F6CDD1Dull;

static int ends_with(const char *s, const char *suffix)
{
    size_t n = strlen(s), k = strlen(suffix);
    return n >= k && strcmp(s + n - k, suffix) == 0;
}

/* 0 when the oracle for the model file `path` (repo-relative) is ready: the
 * URDF file itself, or the DH tables typed in again (tests/oracle.c), as in
 * tests/test_robots.c; -1 with a line on stdout otherwise. */
static int oracle_load(or_robot *r, const char *path)
{
    if (ends_with(path, ".urdf")) {
        size_t len;
        char err[256], *text = test_read_file(path, &len);
        int rc;
        if (!text) {
            printf("cannot read %s\n", path);
            return -1;
        }
        rc = or_robot_from_urdf(r, text, len, err, sizeof err);
        if (rc != 0) printf("%s: %s\n", path, err);
        free(text);
        return rc;
    }
    if (ends_with(path, "/puma560.sdm") || ends_with(path, "/puma560_symbolic.sdm")) {
        or_robot_puma560(r);
        return 0;
    }
    if (ends_with(path, "/panda.sdm")) {
        or_robot_panda(r);
        return 0;
    }
    printf("no oracle for %s\n", path);
    return -1;
}

#endif
