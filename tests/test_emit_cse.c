/* tests/test_emit_cse.c -- shared subexpressions in the text and LaTeX
 * listings (src/codegen/emit.c): a spatial 6-joint chain, whose expressions
 * are DAGs with much sharing, prints temporaries w1, w2, ... once; the text
 * listing reads back line by line (sd_parse, each temporary resolved to its
 * definition) to the derived M, C, G, D, tau, checked numerically; output
 * is deterministic; temporaries never take a model's name; small (lecture)
 * models print without temporaries. */
#include <stdint.h>
#include <stdlib.h>

#include "symdyn/symdyn.h"
#include "fixture.h"

#define CHAIN_HEAD                                                                          \
    "model chain6\n"                                                                        \
    "coord q1 q2 q3 q4 q5 q6 revolute\n"                                                    \
    "param m2 m3 m4 m5 m6 a1 a2 a3 a4 a5 a6 g\n"                                            \
    "gravity 0, 0, -g\n"                                                                    \
    "frame l1 parent world : rotz(q1) transx(a1)\n"                                         \
    "frame l2 parent l1 : rotx(q2) transy(a2)\n"                                            \
    "frame l3 parent l2 : roty(q3) transz(a3)\n"                                            \
    "frame l4 parent l3 : rotz(q4) transx(a4)\n"                                            \
    "frame l5 parent l4 : rotx(q5) transy(a5)\n"                                            \
    "frame l6 parent l5 : roty(q6) transz(a6)\n"                                            \
    "body b3 frame l3 mass m3\n"                                                            \
    "body b4 frame l4 mass m4\n"                                                            \
    "body b5 frame l5 mass m5\n"                                                            \
    "body b6 frame l6 mass m6 inertia 1, 2, 3, 0, 0, 0\n"

/* The chain; the first two bodies' masses are named as given. */
static const char chain_src[] = CHAIN_HEAD "param m1\n"
                                           "body b1 frame l1 mass m1\n"
                                           "body b2 frame l2 mass m2\n";
/* The same with a parameter w1 and a constant z4 (which only the model
 * knows: it is no symbol of the outputs): w and z are taken. */
static const char clash_src[] = CHAIN_HEAD "param w1\n"
                                           "const z4 = 3/2\n"
                                           "body b1 frame l1 mass w1\n"
                                           "body b2 frame l2 mass m2*z4\n";

/* all five fixed prefixes taken (issue 13: without a prefix the listing lost
 * its sharing, the Panda's text growing from 269 KB to 22.9 MB) */
static const char clash_all_src[] = CHAIN_HEAD "param w1 z1 tmp1 cse1 cse_tmp1\n"
                                               "body b1 frame l1 mass w1+z1+tmp1\n"
                                               "body b2 frame l2 mass cse1*cse_tmp1\n";

/* issue 13: tau_2's M_21 coefficient alone was 238 pt wider than the page */
static const char planar3_friction_src[] =
    "model planar3_friction\n"
    "coord q1 q2 q3 revolute\n"
    "param m1 m2 m3 l1 l2 l3 I1 I2 I3 b1 b2 b3 fc1 fc2 fc3 g\n"
    "gravity 0, -g, 0\n"
    "frame link1 parent world : rotz(q1)\n"
    "frame link2 parent link1 : transx(l1) rotz(q2)\n"
    "frame link3 parent link2 : transx(l2) rotz(q3)\n"
    "body b1 frame link1 mass m1 com l1/2, 0, 0 inertia 0, 0, I1, 0, 0, 0\n"
    "body b2 frame link2 mass m2 com l2/2, 0, 0 inertia 0, 0, I2, 0, 0, 0\n"
    "body b3 frame link3 mass m3 com l3/2, 0, 0 inertia 0, 0, I3, 0, 0, 0\n"
    "friction q1 viscous b1 coulomb fc1\n"
    "friction q2 viscous b2 coulomb fc2\n"
    "friction q3 viscous b3 coulomb fc3\n";

/* A malloc'ed copy of a listing (NULL on error). */
static char *emit(const sd_dynamics *d, int latex)
{
    sd_buf b;
    char *r = NULL;
    sd_status st;
    sd_buf_init(&b, d->ctx);
    st = latex ? sd_emit_latex(d, &(sd_latex_opts){.standalone = 1}, &b) : sd_emit_text(d, &b);
    if (st == SD_OK && b.data && (r = malloc(b.len + 1)) != NULL) memcpy(r, b.data, b.len + 1);
    sd_buf_free(&b);
    return r;
}

/* The temporaries read so far: prefix<k> resolves to defs[k-1]; any other
 * name is a symbol.  A temporary used before its definition is unknown. */
typedef struct reader {
    sd_ctx *ctx;
    const char *prefix;
    sd_expr **defs;
    size_t ndefs, cap;
} reader;

static size_t temp_number(const reader *r, const char *name, size_t len)
{
    size_t pl = strlen(r->prefix), i, k = 0;
    if (len <= pl || memcmp(name, r->prefix, pl) != 0 || name[pl] == '0') return 0;
    for (i = pl; i < len; i++) {
        if (name[i] < '0' || name[i] > '9') return 0;
        k = 10 * k + (size_t)(name[i] - '0');
    }
    return k;
}

static int resolve(void *ud, const char *name, size_t len, sd_expr **out)
{
    reader *r = (reader *)ud;
    char buf[128];
    size_t k = temp_number(r, name, len);
    if (k) {
        if (k > r->ndefs) return 1;
        *out = r->defs[k - 1];
        return 0;
    }
    if (len >= sizeof buf) return 1;
    memcpy(buf, name, len);
    buf[len] = '\0';
    *out = sd_expr_sym(r->ctx, buf);
    return *out == NULL;
}

/* The expression of output `lhs` (T, U, L, M[i,j], ...) in d; *ok = 0 for
 * an unknown name. */
static sd_expr *expected(const sd_dynamics *d, const char *lhs, int *ok)
{
    size_t i = 0, j = 0, n = d->n;
    char name[8];
    sd_expr **plain = NULL, **compact = NULL;
    *ok = 1;
    if (strcmp(lhs, "T") == 0) return d->T_compact ? d->T_compact : d->T;
    if (strcmp(lhs, "U") == 0) return d->U_compact ? d->U_compact : d->U;
    if (strcmp(lhs, "L") == 0) return d->L_compact ? d->L_compact : d->L;
    if (sscanf(lhs, "%3[A-Za-z][%zu,%zu]", name, &i, &j) == 3 && i >= 1 && i <= n && j >= 1 &&
        j <= n) {
        if (strcmp(name, "M") == 0) plain = d->M, compact = d->M_compact;
        else if (strcmp(name, "C") == 0) plain = d->C, compact = d->C_compact;
        else *ok = 0;
        i = (i - 1) * n + j - 1;
    } else if (sscanf(lhs, "%3[A-Za-z][%zu]", name, &i) == 2 && i >= 1 && i <= n) {
        if (strcmp(name, "G") == 0) plain = d->G, compact = d->G_compact;
        else if (strcmp(name, "D") == 0) plain = d->D, compact = d->D_compact;
        else if (strcmp(name, "tau") == 0) plain = d->tau, compact = d->tau_compact;
        else *ok = 0;
        i -= 1;
    } else {
        *ok = 0;
    }
    if (!*ok) return NULL;
    if (compact && compact[i]) return compact[i];
    return plain[i];
}

/* Every symbol of the model with a value: coordinates, velocities and
 * accelerations in [-1.5, 1.5], parameters in [0.5, 2]. */
typedef struct point {
    sd_expr *syms[64];
    double vals[64];
    size_t n;
} point;

static uint64_t rng = 0x2545F4914F6CDD1Dull;

static void random_point(const sd_model *m, point *p)
{
    size_t i;
    p->n = 0;
    for (i = 0; i < sd_model_ncoords(m) && p->n + 3 <= 64; i++) {
        p->syms[p->n] = sd_model_q(m, i), p->vals[p->n++] = test_rng_uniform(&rng, -1.5, 1.5);
        p->syms[p->n] = sd_model_qd(m, i), p->vals[p->n++] = test_rng_uniform(&rng, -1.5, 1.5);
        p->syms[p->n] = sd_model_qdd(m, i), p->vals[p->n++] = test_rng_uniform(&rng, -1.5, 1.5);
    }
    for (i = 0; i < sd_model_nparams(m) && p->n < 64; i++)
        p->syms[p->n] = sd_model_param(m, i), p->vals[p->n++] = test_rng_uniform(&rng, 0.5, 2.0);
}

static double value(sd_ctx *ctx, sd_expr *e, const point *p)
{
    double v = NAN;
    if (!e || sd_expr_eval(ctx, e, p->n, p->syms, p->vals, &v) != SD_OK) return NAN;
    return v;
}

/* Reads the text listing back line by line and compares every output with
 * the derivation at two random points.  Returns the number of temporaries
 * (definitions before the first output), or -1 if the listing is malformed. */
static long read_back(const sd_dynamics *d, const char *text, const char *prefix)
{
    reader r;
    sd_parse_opts po;
    const char *s = text;
    size_t nout = 0, n = d->n;
    int line = 0, bad = 0, outputs_started = 0;
    point p[2];
    random_point(d->model, &p[0]);
    random_point(d->model, &p[1]);
    memset(&r, 0, sizeof r);
    r.ctx = d->ctx;
    r.prefix = prefix;
    memset(&po, 0, sizeof po);
    po.resolve = resolve;
    po.resolve_ud = &r;
    while (*s && !bad) {
        const char *eol = strchr(s, '\n'), *eq = strstr(s, " = ");
        char lhs[64];
        sd_expr *e;
        size_t k;
        line++;
        if (!eol) eol = s + strlen(s);
        if (!eq || eq > eol || (size_t)(eq - s) >= sizeof lhs) {
            CHECK_MSG(0, "line %d is not NAME = expr", line);
            bad = 1;
            break;
        }
        memcpy(lhs, s, (size_t)(eq - s));
        lhs[eq - s] = '\0';
        po.line = line;
        po.max_len = (size_t)(eol - eq) + 1;
        e = sd_parse(d->ctx, eq + 3, (size_t)(eol - eq - 3), &po);
        if (!e) {
            CHECK_MSG(0, "line %d (%s): %s", line, lhs, sd_ctx_errmsg(d->ctx));
            bad = 1;
            break;
        }
        k = temp_number(&r, lhs, strlen(lhs));
        if (k) {
            /* temporaries come first, numbered 1, 2, ... in order */
            CHECK_MSG(!outputs_started && k == r.ndefs + 1, "line %d defines %s out of order", line,
                      lhs);
            if (r.ndefs == r.cap) {
                size_t ncap = r.cap ? 2 * r.cap : 64;
                sd_expr **nd = realloc(r.defs, ncap * sizeof *nd);
                if (!nd) {
                    bad = 1;
                    break;
                }
                r.defs = nd;
                r.cap = ncap;
            }
            r.defs[r.ndefs++] = e;
        } else {
            int ok, j;
            sd_expr *want = expected(d, lhs, &ok);
            outputs_started = 1;
            CHECK_MSG(ok, "line %d: unknown output %s", line, lhs);
            nout++;
            for (j = 0; j < 2 && ok; j++) {
                double a = value(d->ctx, e, &p[j]), b = want ? value(d->ctx, want, &p[j]) : 0.0;
                CHECK_MSG(fabs(a - b) <= 1e-9 * (1.0 + fabs(b)), "%s: %.17g vs %.17g", lhs, a, b);
            }
        }
        s = *eol ? eol + 1 : eol;
    }
    CHECK_EQ_INT(nout, 3 + 2 * n * n + 3 * n);
    free(r.defs);
    return bad ? -1 : (long)r.ndefs;
}

/* Length of the listing printed as trees, without temporaries. */
static size_t tree_text_len(const sd_dynamics *d)
{
    sd_buf b;
    size_t i, n = d->n, len;
    sd_buf_init(&b, d->ctx);
    for (i = 0; i < n * n; i++) {
        sd_print_text(d->M_compact ? d->M_compact[i] : d->M[i], &b);
        sd_print_text(d->C_compact ? d->C_compact[i] : d->C[i], &b);
    }
    for (i = 0; i < n; i++) {
        sd_print_text(d->G_compact ? d->G_compact[i] : d->G[i], &b);
        sd_print_text(d->tau_compact ? d->tau_compact[i] : d->tau[i], &b);
    }
    len = b.len;
    sd_buf_free(&b);
    return len;
}

static void check_chain_text(int compact)
{
    test_fixture f;
    char *t, *t2;
    long ntemps;
    CHECK(test_fixture_open(&f, "chain.sdm", chain_src, compact));
    if (!f.d) return;
    t = emit(f.d, 0);
    CHECK(t != NULL);
    if (!t) {
        test_fixture_close(&f);
        return;
    }
    CHECK(strncmp(t, "w1 = ", 5) == 0);
    CHECK(strstr(t, "\nM[1,1] = ") != NULL);
    ntemps = read_back(f.d, t, "w");
    CHECK_MSG(ntemps >= 20, "%ld temporaries", ntemps);
    /* much smaller than the trees */
    CHECK_MSG(strlen(t) * 4 < tree_text_len(f.d), "%zu vs %zu bytes", strlen(t),
              tree_text_len(f.d));
    /* the same again, and the same from a fresh derivation */
    t2 = emit(f.d, 0);
    CHECK(t2 && strcmp(t, t2) == 0);
    free(t2);
    test_fixture_close(&f);
    CHECK(test_fixture_open(&f, "chain.sdm", chain_src, compact));
    if (f.d) {
        t2 = emit(f.d, 0);
        CHECK(t2 && strcmp(t, t2) == 0);
        free(t2);
    }
    test_fixture_close(&f);
    free(t);
}

TEST(chain_text_reads_back)
{
    check_chain_text(0);
}

TEST(chain_compact_text_reads_back)
{
    check_chain_text(1);
}

TEST(chain_latex)
{
    test_fixture f;
    char *t, *t2;
    CHECK(test_fixture_open(&f, "chain.sdm", chain_src, 0));
    if (!f.d) return;
    t = emit(f.d, 1);
    CHECK(t != NULL);
    if (t) {
        const char *defs = strstr(t, "Intermediate quantities");
        const char *first = strstr(t, "w_{1} &= ");
        const char *lagr = strstr(t, "\nT &= ");
        CHECK(defs != NULL && first != NULL && lagr != NULL);
        /* defined before the Lagrangian and the matrices that use them */
        CHECK(defs && first && lagr && defs < first && first < lagr);
        CHECK(strstr(t, "w_{2} &= ") != NULL);
        /* entries by name in the bmatrix and the equations */
        CHECK(strstr(t, "M(q) = \\begin{bmatrix}\n  M_{11} & M_{12}") != NULL);
        CHECK(strstr(t, "\\tau_{1} &= M_{11} \\ddot{q}_{1} + M_{12} \\ddot{q}_{2}") != NULL);
        CHECK(strstr(t, "M_{21}") == NULL); /* symmetric: the upper triangle's names */
        CHECK(strstr(t, " + G_{2}") != NULL);
        /* q1 turns about gravity: its G is an exact 0, not an entry named */
        CHECK(strstr(t, "G_{1}") == NULL);
        CHECK(strlen(t) > 12 && strcmp(t + strlen(t) - 15, "\\end{document}\n") == 0);
        CHECK_MSG(strlen(t) < 200000, "%zu bytes", strlen(t));
    }
    t2 = emit(f.d, 1);
    CHECK(t && t2 && strcmp(t, t2) == 0);
    free(t);
    free(t2);
    test_fixture_close(&f);
}

TEST(names_do_not_clash)
{
    test_fixture f;
    char *t;
    CHECK(test_fixture_open(&f, "chain.sdm", clash_src, 0));
    if (!f.d) return;
    t = emit(f.d, 0);
    CHECK(t != NULL);
    if (t) {
        CHECK(strncmp(t, "tmp1 = ", 7) == 0);
        CHECK(strstr(t, "\nw2 = ") == NULL && strstr(t, "\nz2 = ") == NULL);
        CHECK(read_back(f.d, t, "tmp") >= 20);
    }
    free(t);
    t = emit(f.d, 1);
    CHECK(t && strstr(t, "\\mathit{tmp}_{1} &= ") != NULL);
    free(t);
    test_fixture_close(&f);
}

TEST(all_fixed_prefixes_taken_keeps_sharing)
{
    test_fixture f;
    char *t;
    CHECK(test_fixture_open(&f, "chain.sdm", clash_all_src, 0));
    if (!f.d) return;
    t = emit(f.d, 0);
    CHECK(t != NULL);
    if (t) {
        /* the first generated prefix, and the listing still shared */
        CHECK_MSG(strncmp(t, "wa1 = ", 6) == 0, "%.40s", t);
        CHECK(read_back(f.d, t, "wa") >= 20);
        CHECK_MSG(strlen(t) * 4 < tree_text_len(f.d), "%zu vs %zu bytes", strlen(t),
                  tree_text_len(f.d));
    }
    free(t);
    t = emit(f.d, 1);
    CHECK(t && strstr(t, "\\mathit{wa}_{1} &= ") != NULL);
    free(t);
    test_fixture_close(&f);
}

static size_t count(const char *s, const char *w)
{
    size_t n = 0;
    for (s = strstr(s, w); s; s = strstr(s + 1, w)) n++;
    return n;
}

/* A coefficient sum too wide for a line is opened into \Bigl( ... \Bigr)
 * across rows (pdflatex checks the widths: latex_fits_*); here: the
 * groups are balanced, every row is short in the source too, and a
 * continuation never glues \quad to a name. */
TEST(latex_wide_terms_break)
{
    test_fixture f;
    char *t;
    const char *line;
    CHECK(test_fixture_open(&f, "planar3_friction.sdm", planar3_friction_src, 0));
    if (!f.d) return;
    t = emit(f.d, 1);
    CHECK(t != NULL);
    if (t) {
        CHECK(count(t, "\\Bigl(") >= 1);
        CHECK_EQ_INT((long)count(t, "\\Bigl("), (long)count(t, "\\Bigr)"));
        CHECK(strstr(t, "\\quadw") == NULL && strstr(t, "\\quad\\") == NULL);
        CHECK(strstr(t, "\\Bigl(I_{2} + I_{3}") != NULL);
        for (line = t; *line; line = strchr(line, '\n') ? strchr(line, '\n') + 1 : line + strlen(line)) {
            const char *end = strchr(line, '\n');
            size_t len = end ? (size_t)(end - line) : strlen(line);
            CHECK_MSG(len < 400, "a %zu-byte row: %.80s", len, line);
        }
    }
    free(t);
    test_fixture_close(&f);
}

TEST(small_models_have_no_temporaries)
{
    test_fixture f;
    char *t;
    CHECK(test_fixture_open(&f, "chain.sdm", test_planar2_src(), 1));
    if (!f.d) return;
    t = emit(f.d, 0);
    CHECK(t && strncmp(t, "T = ", 4) == 0 && strstr(t, "w1") == NULL);
    CHECK(t && read_back(f.d, t, "w") == 0);
    free(t);
    t = emit(f.d, 1);
    CHECK(t && strstr(t, "Intermediate") == NULL && strstr(t, "w_{") == NULL);
    /* the textbook equation with the entries written out */
    CHECK(t && strstr(t, "\\tau_{1} &= \\left(") != NULL);
    free(t);
    test_fixture_close(&f);
}

int main(void)
{
    RUN(chain_text_reads_back);
    RUN(chain_compact_text_reads_back);
    RUN(chain_latex);
    RUN(names_do_not_clash);
    RUN(all_fixed_prefixes_taken_keeps_sharing);
    RUN(latex_wide_terms_break);
    RUN(small_models_have_no_temporaries);
    return TEST_REPORT();
}
