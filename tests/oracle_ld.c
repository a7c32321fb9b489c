/*
 * tests/oracle_ld.c -- tests/oracle.c in long double, see oracle_ld.h.
 * The system headers come first, so the macros below reach only the
 * oracle's own code: its cos/sin/sqrt/strtod calls become the long double
 * functions (without that the arithmetic would be long double but the
 * joint rotations only double).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "import/xml.h"
#include "oracle_ld.h"

#define double long double
#define cos cosl
#define sin sinl
#define sqrt sqrtl
#define strtod strtold
#include "oracle.c"
