/*
 * tests/gen_robot.c -- seeded random URDF robots with generic geometry
 * (tests/gen_robot.h).
 */
#include "gen_robot.h"
#include "test_rng.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct gbuf {
    char *s;
    size_t n, cap;
    int failed;
} gbuf;

#if defined(__GNUC__)
__attribute__((format(printf, 2, 3)))
#endif
static void put(gbuf *b, const char *fmt, ...);

static void put(gbuf *b, const char *fmt, ...)
{
    va_list ap;
    int k;
    if (b->failed) return;
    for (;;) {
        va_start(ap, fmt);
        k = vsnprintf(b->s + b->n, b->cap - b->n, fmt, ap);
        va_end(ap);
        if (k < 0) {
            b->failed = 1;
            return;
        }
        if ((size_t)k < b->cap - b->n) break;
        {
            size_t nc = b->cap * 2 + (size_t)k + 1;
            char *ns = realloc(b->s, nc);
            if (!ns) {
                b->failed = 1;
                return;
            }
            b->s = ns;
            b->cap = nc;
        }
    }
    b->n += (size_t)k;
}

/* an integer in [lo, hi] */
static long long irand(uint64_t *st, long long lo, long long hi)
{
    return lo + (long long)(test_rng_next(st) % (uint64_t)(hi - lo + 1));
}

/* Numbers are kept in millionths and printed from the integer, so the text
 * depends neither on the locale nor on the platform's printf of doubles. */
static void put_micro(gbuf *b, long long v)
{
    unsigned long long m = v < 0 ? (unsigned long long)0 - (unsigned long long)v : (unsigned long long)v;
    put(b, "%s%llu.%06llu", v < 0 ? "-" : "", m / 1000000, m % 1000000);
}

static void put_triple(gbuf *b, const char *attr, const long long v[3])
{
    put(b, " %s=\"", attr);
    for (int k = 0; k < 3; k++) {
        if (k) put(b, " ");
        put_micro(b, v[k]);
    }
    put(b, "\"");
}

static void put_origin(gbuf *b, uint64_t *st, long long reach)
{
    long long xyz[3], rpy[3];
    for (int k = 0; k < 3; k++) xyz[k] = irand(st, -reach, reach);
    for (int k = 0; k < 3; k++) rpy[k] = irand(st, -3141592, 3141592);
    put(b, "<origin");
    put_triple(b, "xyz", xyz);
    put_triple(b, "rpy", rpy);
    put(b, "/>");
}

/* A physical inertia: three point masses about the centre of mass plus a
 * little on the diagonal, so that the tensor printed to six decimals stays
 * positive definite and satisfies the triangle inequalities.  Computed in
 * integers (micro-units, the products scaled back) for reproducibility. */
static void put_link(gbuf *b, uint64_t *st, const char *name)
{
    long long mass = irand(st, 200000, 5000000), I[9] = {0}, com[3];
    for (int k = 0; k < 3; k++) com[k] = irand(st, -200000, 200000);
    for (int p = 0; p < 3; p++) {
        long long r[3], r2 = 0;
        for (int k = 0; k < 3; k++) r[k] = irand(st, -300000, 300000), r2 += r[k] * r[k] / 1000000;
        /* each point has a tenth of the mass: w r^2 in micro-units */
        for (int a = 0; a < 3; a++)
            for (int c = 0; c < 3; c++)
                I[3 * a + c] += mass / 10 * ((a == c ? r2 : 0) - r[a] * r[c] / 1000000) / 1000000;
    }
    for (int a = 0; a < 3; a++) I[4 * a] += mass / 100;
    put(b, "<link name=\"%s\"><inertial>", name);
    {
        long long rpy[3];
        for (int k = 0; k < 3; k++) rpy[k] = irand(st, -3141592, 3141592);
        put(b, "<origin");
        put_triple(b, "xyz", com);
        put_triple(b, "rpy", rpy);
        put(b, "/>");
    }
    put(b, "<mass value=\"");
    put_micro(b, mass);
    put(b, "\"/><inertia");
    {
        static const char *const nm[6] = {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"};
        static const int at[6] = {0, 1, 2, 4, 5, 8};
        for (int k = 0; k < 6; k++) {
            put(b, " %s=\"", nm[k]);
            put_micro(b, I[at[k]]);
            put(b, "\"");
        }
    }
    put(b, "/></inertial></link>\n");
}

char *gen_robot_urdf(const gen_robot_spec *spec, size_t *len)
{
    gbuf b = {NULL, 0, 0, 0};
    uint64_t st;
    int nlinks = 0;
    char name[32], pname[32];
    if (!spec || spec->njoints < 1 || spec->njoints > GEN_ROBOT_MAX_JOINTS) return NULL;
    /* a zero state would stay zero; mix the seed so that nearby seeds differ */
    st = spec->seed * 0x9E3779B97F4A7C15ull + 0x2545F4914F6CDD1Dull;
    if (!st) st = 1;
    for (int k = 0; k < 8; k++) test_rng_next(&st);
    b.cap = 4096;
    b.s = malloc(b.cap);
    if (!b.s) return NULL;
    put(&b, "<?xml version=\"1.0\"?>\n<robot name=\"gen_%llu_%d%s\">\n<link name=\"base\"/>\n",
        (unsigned long long)spec->seed, spec->njoints, spec->tree ? "_tree" : "");
    for (int j = 1; j <= spec->njoints; j++) {
        int parent = spec->tree ? (int)irand(&st, 0, nlinks) : nlinks;
        int prismatic = (spec->flags & GEN_ROBOT_PRISMATIC) && irand(&st, 0, 4) == 0;
        long long axis[3];
        nlinks++;
        snprintf(name, sizeof name, "l%d", nlinks);
        if (parent) snprintf(pname, sizeof pname, "l%d", parent);
        else snprintf(pname, sizeof pname, "base");
        put_link(&b, &st, name);
        if (irand(&st, 0, 9) < 3) { /* an axis as CAD often has it: a unit axis */
            int k = (int)irand(&st, 0, 2);
            axis[0] = axis[1] = axis[2] = 0;
            axis[k] = irand(&st, 0, 1) ? 1000000 : -1000000;
        } else {
            double n2;
            do {
                for (int k = 0; k < 3; k++) axis[k] = irand(&st, -1000000, 1000000);
                n2 = ((double)axis[0] * axis[0] + (double)axis[1] * axis[1] + (double)axis[2] * axis[2]) * 1e-12;
            } while (n2 < 0.04 || n2 > 1);
        }
        put(&b, "<joint name=\"j%d\" type=\"%s\"><parent link=\"%s\"/><child link=\"%s\"/>", j,
            prismatic ? "prismatic" : "revolute", pname, name);
        put_origin(&b, &st, 400000);
        put(&b, "<axis");
        put_triple(&b, "xyz", axis);
        put(&b, "/><limit lower=\"-3\" upper=\"3\" effort=\"100\" velocity=\"5\"/></joint>\n");
        if ((spec->flags & GEN_ROBOT_FIXED) && irand(&st, 0, 3) == 0 &&
            nlinks < 2 * GEN_ROBOT_MAX_JOINTS) {
            int fp = nlinks;
            nlinks++;
            snprintf(pname, sizeof pname, "l%d", fp);
            snprintf(name, sizeof name, "l%d", nlinks);
            put_link(&b, &st, name);
            put(&b, "<joint name=\"fixed%d\" type=\"fixed\"><parent link=\"%s\"/><child link=\"%s\"/>",
                nlinks, pname, name);
            put_origin(&b, &st, 300000);
            put(&b, "</joint>\n");
        }
    }
    put(&b, "</robot>\n");
    if (b.failed) {
        free(b.s);
        return NULL;
    }
    if (len) *len = b.n;
    return b.s;
}

#ifdef GEN_ROBOT_MAIN
int main(int argc, char **argv)
{
    gen_robot_spec s = {0, 0, 0, 0};
    size_t len;
    char *t;
    if (argc < 3) {
        fprintf(stderr, "usage: gen_robot SEED NJOINTS [tree] [prismatic] [fixed]\n");
        return 2;
    }
    s.seed = strtoull(argv[1], NULL, 10);
    s.njoints = atoi(argv[2]);
    for (int i = 3; i < argc; i++) {
        if (!strcmp(argv[i], "tree")) s.tree = 1;
        else if (!strcmp(argv[i], "prismatic")) s.flags |= GEN_ROBOT_PRISMATIC;
        else if (!strcmp(argv[i], "fixed")) s.flags |= GEN_ROBOT_FIXED;
        else {
            fprintf(stderr, "gen_robot: unknown option %s\n", argv[i]);
            return 2;
        }
    }
    t = gen_robot_urdf(&s, &len);
    if (!t) {
        fprintf(stderr, "gen_robot: bad spec (1 <= NJOINTS <= %d)\n", GEN_ROBOT_MAX_JOINTS);
        return 2;
    }
    fwrite(t, 1, len, stdout);
    free(t);
    return 0;
}
#endif
