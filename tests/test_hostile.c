/* tests/test_hostile.c -- the hostile-input catalogue.
 *
 * Every case is an input a user (or an attacker) can hand to symdyn, with the
 * exact outcome it must have:
 *  - through the library (sd_model_load + sd_model_derive + sd_codegen_c):
 *    the status, a substring of the message, and the line and column of
 *    sd_ctx_error_pos();
 *  - through the CLI (`symdyn c FILE -o DIR/out.h`): exit status 1, the
 *    message on stderr, and NOTHING written: the output directory holds no
 *    out.h and no temporary file afterwards.
 * Cases that must succeed (C keywords as names, a triangle-inequality
 * violation) check the warning and that the generated header compiles.
 * Inputs are in tests/hostile/; the huge ones (a line over the size cap,
 * 10^6 nested parentheses, deep XML) are written to a temporary directory.
 * The deep-nesting inputs also run under `ulimit -s 256` (256 KiB stack).
 * Run from the repository root (ctest does). */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "symdyn/symdyn.h"
#include "test.h"

#define H "tests/hostile/"

typedef struct hcase {
    const char *file;     /* under tests/hostile/ unless it starts with '/' */
    sd_status status;     /* SD_OK: must derive and generate */
    const char *msg;      /* substring of the error (or, for SD_OK, a warning) */
    int line, col;        /* expected sd_ctx_error_pos (0: not checked) */
    size_t budget;        /* node budget (0: default); the CLI gets --max-nodes */
    const char *known;    /* a reported deviation: the status is then not enforced
                           * unless SYMDYN_HOSTILE_STRICT=1 */
} hcase;

/* Deviations from the documented contract, reported to the module owners,
 * are tagged with a `known` string: printed as KNOWN ISSUE on every run so
 * they stay visible; SYMDYN_HOSTILE_STRICT=1 makes them failures (once fixed,
 * drop the tag).  None at present: 1e999 was one (SD_EPARSE where expr.h
 * named it as the example of SD_EOVERFLOW); it is a syntax-level error with a
 * position, and expr.h now gives a real overflow as the example. */

static int strict_mode(void)
{
    const char *s = getenv("SYMDYN_HOSTILE_STRICT");
    return s && s[0] == '1';
}

static int verbose_mode(void)
{
    const char *s = getenv("SYMDYN_HOSTILE_VERBOSE");
    return s && s[0] == '1';
}

/* Whether a status mismatch counts; prints a known deviation instead. */
static int status_enforced(const char *what, const char *known, sd_status got, sd_status want)
{
    if (!known || got == want || strict_mode()) return 1;
    printf("KNOWN ISSUE %s: %s\n", what, known);
    return 0;
}

static const hcase cases[] = {
    /* file-level */
    {"empty.sdm", SD_EINVAL, "empty model: no coordinates", 1, 1, 0, NULL},
    {"nul_byte.sdm", SD_EPARSE, "NUL byte", 2, 8, 0, NULL},
    {"invalid_utf8.sdm", SD_EPARSE, "invalid UTF-8", 3, 8, 0, NULL},
    /* expressions (statement on line 4, expression from column 11) */
    {"unbalanced_parens.sdm", SD_EPARSE, "expected ')'", 4, 28, 0, NULL},
    {"extra_paren.sdm", SD_EPARSE, "unbalanced ')'", 4, 29, 0, NULL},
    {"trailing_operator.sdm", SD_EPARSE, "expected an operand", 4, 13, 0, NULL},
    {"unknown_function.sdm", SD_EPARSE, "unknown function 'cosh'", 4, 17, 0, NULL},
    {"wrong_arity.sdm", SD_EPARSE, "sin takes 1 argument, got 2", 4, 17, 0, NULL},
    {"unknown_symbol.sdm", SD_EPARSE, "unknown symbol 'k'", 4, 13, 0, NULL},
    {"decimal_comma.sdm", SD_EPARSE, "',' is not a decimal point", 4, 12, 0, NULL},
    {"nan_literal.sdm", SD_EPARSE, "'nan'/'inf' are not numbers", 4, 11, 0, NULL},
    {"inf_literal.sdm", SD_EPARSE, "'nan'/'inf' are not numbers", 4, 11, 0, NULL},
    {"huge_literal.sdm", SD_EPARSE, "number out of range '1e999'", 4, 11, 0, NULL},
    {"number_suffix.sdm", SD_EPARSE, "invalid number '1.5abc'", 4, 14, 0, NULL},
    {"division_by_zero.sdm", SD_EDOMAIN, "division by zero", 4, 18, 0, NULL},
    {"log_of_zero.sdm", SD_EDOMAIN, "log(0)", 4, 19, 0, NULL},
    {"zero_negative_power.sdm", SD_EDOMAIN, "division by zero", 4, 26, 0, NULL},
    /* statements */
    {"wrong_vector_length.sdm", SD_EPARSE, "expected 3 components, got 2", 4, 9, 0, NULL},
    {"zero_mass.sdm", SD_EINVAL, "mass must be positive", 4, 14, 0, NULL},
    {"negative_mass.sdm", SD_EINVAL, "mass must be positive", 4, 14, 0, NULL},
    {"duplicate_coord.sdm", SD_EINVAL, "duplicate name 'q'", 3, 7, 0, NULL},
    {"duplicate_param.sdm", SD_EINVAL, "duplicate name 'm'", 4, 7, 0, NULL},
    {"param_shadows_velocity.sdm", SD_EINVAL, "q_dot", 3, 7, 0, NULL},
    {"asymmetric_inertia.sdm", SD_EINVAL, "not symmetric", 4, 0, 0, NULL},
    {"dh_unknown_param.sdm", SD_EPARSE, "unknown DH parameter 'b'", 3, 0, 0, NULL},
    {"dh_duplicate_param.sdm", SD_EPARSE, "duplicate DH parameter 'a'", 3, 0, 0, NULL},
    {"dh_missing_value.sdm", SD_EPARSE, "expected a value for DH parameter 'alpha'", 3, 37, 0,
     NULL},
    {"dh_bad_convention.sdm", SD_EPARSE, "expected 'standard' or 'modified'", 3, 4, 0, NULL},
    /* masses too small for double precision say so, with the number */
    {"underflow_mass.sdm", SD_EINVAL, "'2^-1080' is 0 in double precision", 4, 14, 0, NULL},
    {"subnormal_mass.sdm", SD_EINVAL, "'1e-320' = 1e-320 is subnormal", 4, 14, 0, NULL},
    {"urdf_underflow_mass.urdf", SD_EINVAL, "mass 7.96e-326 of link 'l1' underflows to 0", 4, 28,
     0, NULL},
    {"urdf_subnormal_mass.urdf", SD_EINVAL, "mass 1e-320 of link 'l1' is subnormal", 4, 28, 0,
     NULL},
    /* derivation: errors in what a statement gave are reported at it */
    {"mass_overflow.sdm", SD_EOVERFLOW, "overflow (inf) in the mass matrix, from point 'p'", 4, 1,
     0, NULL},
    {"mass_overflow_body.sdm", SD_EOVERFLOW,
     "overflow (-inf) in the potential energy, from body 'b'", 5, 3, 0, NULL},
    {"kinetic_not_quadratic.sdm", SD_EINVAL, "kinetic term is not a quadratic form", 5, 4, 0,
     NULL},
    {"../../examples/lecture/planar2.sdm", SD_EBUDGET, "node budget", 0, 0, 50, NULL},
    /* must work */
    {"triangle_inequality.sdm", SD_OK, "triangle inequality", 0, 0, 0, NULL},
    {"non_pd_inertia.sdm", SD_OK, "negative principal moment", 0, 0, 0, NULL},
    /* the reader is chosen by content, not by name (.xml URDF files) */
    {"urdf_named_xml.xml", SD_OK, "negative principal moment", 0, 0, 0, NULL},
    {"sdm_named_xml.xml", SD_OK, NULL, 0, 0, 0, NULL},
    {"lt_garbage.sdm", SD_EPARSE, "expected an element name", 2, 2, 0, NULL},
    {"c_keywords.sdm", SD_OK, NULL, 0, 0, 0, NULL},
    {"urdf_c_keywords.urdf", SD_OK, NULL, 0, 0, 0, NULL},
    /* URDF */
    {"urdf_malformed.urdf", SD_EPARSE, "does not match", 0, 0, 0, NULL},
    {"urdf_missing_attribute.urdf", SD_EINVAL, "needs the attribute 'type'", 5, 3, 0, NULL},
    {"urdf_unknown_joint_type.urdf", SD_EINVAL, "unknown joint type 'spherical'", 5, 0, 0, NULL},
    {"urdf_duplicate_link.urdf", SD_EINVAL, "l1", 5, 0, 0, NULL},
    {"urdf_two_parents.urdf", SD_EINVAL, "l1", 0, 0, 0, NULL},
    {"urdf_cycle.urdf", SD_EINVAL, "has two parents", 8, 67, 0, NULL},
    {"urdf_cycle_no_root.urdf", SD_EINVAL, "the joints form a cycle", 5, 3, 0, NULL},
    {"urdf_empty_robot.urdf", SD_EINVAL, "robot has no links", 2, 1, 0, NULL},
    {"urdf_zero_axis.urdf", SD_EINVAL, "axis", 5, 0, 0, NULL},
    {"urdf_name_collision.urdf", SD_EINVAL, "link_1", 0, 0, 0, NULL},
    {"urdf_link_name_collision.urdf", SD_EINVAL, "link_1", 0, 0, 0, NULL},
    {"urdf_doctype.urdf", SD_EPARSE, "DOCTYPE and ENTITY declarations are not supported", 2, 1, 0, NULL},
    {"urdf_entity.urdf", SD_EPARSE, "unknown entity '&m;'", 3, 15, 0, NULL},
    {"urdf_bad_number.urdf", SD_EPARSE, "'1,5'", 0, 0, 0, NULL},
    {"urdf_missing_child.urdf", SD_EINVAL, "nowhere", 0, 0, 0, NULL},
};

static const char *status_name(sd_status st)
{
    static const char *const names[] = {"SD_OK",     "SD_ENOMEM", "SD_EBUDGET", "SD_EOVERFLOW",
                                        "SD_EDOMAIN", "SD_EPARSE", "SD_EINVAL", "SD_EIO"};
    return (unsigned)st < sizeof names / sizeof names[0] ? names[st] : "?";
}

static char tmpdir[256];
static int have_cc = -1;

static int sh(const char *cmd)
{
    int st = system(cmd);
    if (st == -1 || !WIFEXITED(st)) return -1;
    return WEXITSTATUS(st);
}


/* Number of entries in dir other than . and .. and `except`. */
static int dir_entries(const char *dir, const char *except)
{
    DIR *dp = opendir(dir);
    int n = 0;
    struct dirent *de;
    if (!dp) return -1;
    while ((de = readdir(dp)) != NULL) {
        if (strcmp(de->d_name, ".") == 0 || strcmp(de->d_name, "..") == 0) continue;
        if (except && strcmp(de->d_name, except) == 0) continue;
        n++;
    }
    closedir(dp);
    return n;
}

static void path_of(const hcase *c, char *buf, size_t cap)
{
    if (c->file[0] == '/') snprintf(buf, cap, "%s", c->file);
    else snprintf(buf, cap, H "%s", c->file);
}

/* The generated header must compile as C99 with warnings as errors. */
static void check_header_compiles(const char *label, const char *hdr_text, size_t len)
{
    if (have_cc < 0) have_cc = sh("cc --version >/dev/null 2>&1") == 0;
    if (!have_cc) return;
    char h[512], c[512], cmd[2048];
    snprintf(h, sizeof h, "%s/gen.h", tmpdir);
    snprintf(c, sizeof c, "%s/gen.c", tmpdir);
    FILE *f = fopen(h, "wb");
    CHECK(f != NULL);
    if (!f) return;
    fwrite(hdr_text, 1, len, f);
    fclose(f);
    f = fopen(c, "wb");
    CHECK(f != NULL);
    if (!f) return;
    fprintf(f, "#include \"gen.h\"\nint gen_dummy(void);\nint gen_dummy(void) { return 0; }\n");
    fclose(f);
    snprintf(cmd, sizeof cmd,
             "cc -std=c99 -Wall -Wextra -Werror -pedantic -c '%s' -o '%s/gen.o' 2>'%s/cc.err'", c,
             tmpdir, tmpdir);
    int rc = sh(cmd);
    CHECK_MSG(rc == 0, "%s: the generated header does not compile (see %s/cc.err)", label, tmpdir);
    if (rc == 0) {
        remove(h);
        remove(c);
        snprintf(h, sizeof h, "%s/gen.o", tmpdir);
        remove(h);
        snprintf(h, sizeof h, "%s/cc.err", tmpdir);
        remove(h);
    }
}

static void run_library(const hcase *c)
{
    char path[512];
    path_of(c, path, sizeof path);
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    CHECK(ctx != NULL);
    if (!ctx) return;
    if (c->budget) sd_ctx_set_node_budget(ctx, c->budget);
    sd_model *m = sd_model_load(ctx, path);
    sd_dynamics *d = m ? sd_model_derive(m, NULL) : NULL;
    sd_buf b;
    sd_buf_init(&b, ctx);
    sd_status cg = d ? sd_codegen_c(d, NULL, &b) : SD_EINVAL;
    sd_status st = sd_ctx_status(ctx);
    const char *msg = sd_ctx_errmsg(ctx);
    int line = 0, col = 0;
    sd_ctx_error_pos(ctx, &line, &col);
    if (c->status == SD_OK) {
        CHECK_MSG(m && d && cg == SD_OK, "%s: must work, got %s: %s", c->file, status_name(st),
                  msg);
        if (c->msg) {
            int found = 0;
            for (size_t i = 0; m && i < sd_model_nwarnings(m); i++)
                if (strstr(sd_model_warning(m, i), c->msg)) found = 1;
            CHECK_MSG(found, "%s: no warning containing \"%s\"", c->file, c->msg);
        }
        if (cg == SD_OK) check_header_compiles(c->file, b.data, b.len);
    } else {
        CHECK_MSG(!(m && d && cg == SD_OK), "%s: accepted, expected %s", c->file,
                  status_name(c->status));
        if (verbose_mode()) printf("%-32s %-12s %d:%d  %s\n", c->file, status_name(st), line, col, msg);
        if (status_enforced(c->file, c->known, st, c->status))
            CHECK_MSG(st == c->status, "%s: status %s, expected %s (%s)", c->file,
                      status_name(st), status_name(c->status), msg);
        CHECK_MSG(msg && strstr(msg, c->msg), "%s: message \"%s\" lacks \"%s\"", c->file, msg,
                  c->msg);
        if (c->line)
            CHECK_MSG(line == c->line, "%s: error line %d, expected %d (%s)", c->file, line,
                      c->line, msg);
        if (c->col)
            CHECK_MSG(col == c->col, "%s: error column %d, expected %d (%s)", c->file, col,
                      c->col, msg);
        /* File errors carry the path and position in the message too. */
        if (c->line && c->col) {
            char pre[600];
            snprintf(pre, sizeof pre, "%s:%d:%d: error: ", path, c->line, c->col);
            CHECK_MSG(strncmp(msg, pre, strlen(pre)) == 0, "%s: message \"%s\" does not start "
                      "with \"%s\"", c->file, msg, pre);
        }
    }
    sd_buf_free(&b);
    sd_dynamics_free(d);
    sd_model_free(m);
    sd_ctx_free(ctx);
}

static const char *cli(void)
{
    const char *p = getenv("SYMDYN_CLI");
    return p && p[0] && access(p, X_OK) == 0 ? p : NULL;
}

/* Runs `symdyn c` on the case with -o into an empty directory. */
static void run_cli(const hcase *c, int ulimit_stack)
{
    const char *exe = cli();
    if (!exe) return;
    char path[512], outdir[512], out[600], err[600], cmd[4096], extra[64] = "";
    path_of(c, path, sizeof path);
    snprintf(outdir, sizeof outdir, "%s/out", tmpdir);
    mkdir(outdir, 0700);
    snprintf(out, sizeof out, "%s/out.h", outdir);
    snprintf(err, sizeof err, "%s/stderr", tmpdir);
    if (c->budget) snprintf(extra, sizeof extra, "--max-nodes %zu ", c->budget);
    if (ulimit_stack)
        snprintf(cmd, sizeof cmd, "sh -c \"ulimit -s %d && exec %s c %s%s -o %s\" >/dev/null 2>%s",
                 ulimit_stack, exe, extra, path, out, err);
    else
        snprintf(cmd, sizeof cmd, "'%s' c %s'%s' -o '%s' >/dev/null 2>'%s'", exe, extra, path,
                 out, err);
    int rc = sh(cmd);
    char *e = test_read_file(err, NULL);
    if (c->status == SD_OK) {
        CHECK_MSG(rc == 0, "CLI %s: exit %d: %s", c->file, rc, e ? e : "");
        CHECK_MSG(access(out, R_OK) == 0, "CLI %s: no output written", c->file);
        if (c->msg) CHECK_MSG(e && strstr(e, c->msg), "CLI %s: no warning \"%s\" on stderr",
                              c->file, c->msg);
    } else {
        CHECK_MSG(rc == 1, "CLI %s: exit %d, expected 1: %s", c->file, rc, e ? e : "");
        CHECK_MSG(e && strstr(e, c->msg), "CLI %s: stderr \"%s\" lacks \"%s\"", c->file,
                  e ? e : "", c->msg);
        CHECK_MSG(e && strstr(e, "error"), "CLI %s: stderr without 'error'", c->file);
        CHECK_MSG(dir_entries(outdir, NULL) == 0,
                  "CLI %s: something was written to %s on error", c->file, outdir);
    }
    free(e);
    remove(out);
    remove(err);
    /* leftovers (temporary files) are counted above; clean them so the
     * next case starts empty */
    DIR *dp = opendir(outdir);
    struct dirent *de;
    while (dp && (de = readdir(dp)) != NULL) {
        char f[1200];
        if (de->d_name[0] == '.') continue;
        snprintf(f, sizeof f, "%s/%s", outdir, de->d_name);
        remove(f);
    }
    if (dp) closedir(dp);
}

TEST(catalogue)
{
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char path[512];
        path_of(&cases[i], path, sizeof path);
        CHECK_MSG(access(path, R_OK) == 0, "%s missing (run from the repository root)", path);
        if (access(path, R_OK) != 0) continue;
        run_library(&cases[i]);
        run_cli(&cases[i], 0);
    }
}

/* ------------------------------------------------------------------------ */
/* Generated inputs                                                          */

static void write_file(const char *path, const char *head, const char *fill, size_t nfill,
                       const char *mid, const char *fill2, size_t nfill2, const char *tail)
{
    FILE *f = fopen(path, "wb");
    CHECK(f != NULL);
    if (!f) return;
    fputs(head, f);
    for (size_t i = 0; i < nfill; i++) fputs(fill, f);
    fputs(mid, f);
    for (size_t i = 0; i < nfill2; i++) fputs(fill2, f);
    fputs(tail, f);
    fclose(f);
}

TEST(generated_inputs)
{
    char p[8][600];
    snprintf(p[0], sizeof p[0], "%s/long_line.sdm", tmpdir);
    write_file(p[0], "model big\ncoord q\n# ", "x", 70000, "\n", "", 0, "");
    snprintf(p[1], sizeof p[1], "%s/parens_1e6.sdm", tmpdir);
    write_file(p[1], "model deep\ncoord q\npotential ", "(", 1000000, "q", ")", 1000000, "\n");
    snprintf(p[2], sizeof p[2], "%s/parens_60000.sdm", tmpdir);
    write_file(p[2], "model deep\ncoord q\npotential ", "(", 30000, "q", ")", 30000, "\n");
    snprintf(p[3], sizeof p[3], "%s/deep.urdf", tmpdir);
    write_file(p[3], "<robot name=\"r\">", "<a>", 100000, "", "</a>", 100000, "</robot>\n");
    snprintf(p[4], sizeof p[4], "%s/long_param_line.sdm", tmpdir);
    write_file(p[4], "model big\ncoord q\nparam ", "a,", 40000, "b\n", "", 0, "");
    const hcase gen[] = {
        {p[0], SD_EPARSE, "line longer than 65536 bytes", 3, 65537, 0, NULL},
        {p[1], SD_EPARSE, "line longer than 65536 bytes", 3, 65537, 0, NULL},
        {p[2], SD_EPARSE, "nested too deeply", 3, 0, 0, NULL},
        {p[3], SD_EPARSE, "nested deeper than", 1, 0, 0, NULL},
        {p[4], SD_EPARSE, "line longer than 65536 bytes", 3, 65537, 0, NULL},
    };
    for (size_t i = 0; i < sizeof gen / sizeof gen[0]; i++) {
        run_library(&gen[i]);
        run_cli(&gen[i], 0);
    }
    /* The deep ones again with a 256 KiB stack: bounded depth means no
     * stack overflow even there. */
    for (size_t i = 1; i <= 3; i++) run_cli(&gen[i], 256);

    /* sd_parse directly: 10^6 nested parentheses fit SD_PARSE_MAX_LEN
     * (2^20) when only the opening ones are given. */
    size_t n = 1000000;
    char *text = malloc(n + 2);
    CHECK(text != NULL);
    if (!text) return;
    memset(text, '(', n);
    text[n] = 'x';
    text[n + 1] = 0;
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    CHECK(ctx != NULL);
    if (ctx) {
        sd_expr *e = sd_parse(ctx, text, n + 1, NULL);
        int line = 0, col = 0;
        sd_ctx_error_pos(ctx, &line, &col);
        CHECK(e == NULL);
        CHECK_EQ_INT(sd_ctx_status(ctx), SD_EPARSE);
        CHECK_MSG(strstr(sd_ctx_errmsg(ctx), "nested too deeply") != NULL, "%s",
                  sd_ctx_errmsg(ctx));
        CHECK_EQ_INT(line, 1);
        CHECK_MSG(col >= 1 && col <= SD_PARSE_MAX_DEPTH + 2, "column %d", col);
        /* and over the length cap */
        sd_ctx_clear_error(ctx);
        char *big = malloc(SD_PARSE_MAX_LEN + 10);
        CHECK(big != NULL);
        if (big) {
            memset(big, ' ', SD_PARSE_MAX_LEN + 9);
            big[0] = 'x';
            e = sd_parse(ctx, big, SD_PARSE_MAX_LEN + 9, NULL);
            CHECK(e == NULL);
            CHECK_MSG(sd_ctx_status(ctx) == SD_EPARSE || sd_ctx_status(ctx) == SD_EINVAL,
                      "status %d: %s", (int)sd_ctx_status(ctx), sd_ctx_errmsg(ctx));
            free(big);
        }
        sd_ctx_free(ctx);
    }
    free(text);
    for (size_t i = 0; i < 5; i++) remove(p[i]);
}

/* The expression parser alone: exact message and column. */
TEST(parser_cases)
{
    static const struct {
        const char *text;
        sd_status status;
        const char *msg;
        int col;
        const char *known;
    } pc[] = {
        {"", SD_EPARSE, "expected an operand", 1, NULL},
        {"2*", SD_EPARSE, "expected an operand", 3, NULL},
        {"(x + 1", SD_EPARSE, "expected ')'", 7, NULL},
        {"x + 1)", SD_EPARSE, "unbalanced ')'", 6, NULL},
        {"cosh(x)", SD_EPARSE, "unknown function 'cosh'", 1, NULL},
        {"sin(x, y)", SD_EPARSE, "sin takes 1 argument, got 2", 1, NULL},
        {"1,5", SD_EPARSE, "',' is not a decimal point", 2, NULL},
        {"nan", SD_EPARSE, "'nan'/'inf' are not numbers", 1, NULL},
        {"inf", SD_EPARSE, "'nan'/'inf' are not numbers", 1, NULL},
        {"1e999", SD_EPARSE, "number out of range '1e999'", 1, NULL},
        {"1e300*1e300", SD_EOVERFLOW, "numeric overflow", 0, NULL},
        {"1e300^2", SD_EOVERFLOW, "numeric overflow", 6, NULL},
        {"1.5abc", SD_EPARSE, "invalid number '1.5abc'", 4, NULL},
        {"x/0", SD_EDOMAIN, "division by zero", 2, NULL},
        {"x/(y - y)", SD_EDOMAIN, "division by zero", 2, NULL},
        /* builder errors get the operator's or the function's position too */
        {"0^-1", SD_EDOMAIN, "division by zero", 2, NULL},
        {"x + 2*(0)^(-1)", SD_EDOMAIN, "division by zero", 10, NULL},
        {"log(0)", SD_EDOMAIN, "log(0)", 1, NULL},
        {"x*log(0)", SD_EDOMAIN, "log(0)", 3, NULL},
        {"sqrt(-4)", SD_EDOMAIN, "negative number", 1, NULL},
        {"x @ y", SD_EPARSE, "invalid character '@'", 3, NULL},
        {"x\x01", SD_EPARSE, "invalid character", 2, NULL},
    };
    for (size_t i = 0; i < sizeof pc / sizeof pc[0]; i++) {
        sd_ctx *ctx = sd_ctx_new(NULL, NULL);
        CHECK(ctx != NULL);
        if (!ctx) return;
        sd_expr *e = sd_parse(ctx, pc[i].text, strlen(pc[i].text), NULL);
        int line = 0, col = 0;
        sd_ctx_error_pos(ctx, &line, &col);
        CHECK_MSG(e == NULL, "\"%s\" accepted", pc[i].text);
        if (verbose_mode())
            printf("parse %-14s %-12s %d:%d  %s\n", pc[i].text, status_name(sd_ctx_status(ctx)),
                   line, col, sd_ctx_errmsg(ctx));
        if (status_enforced(pc[i].text, pc[i].known, sd_ctx_status(ctx), pc[i].status))
            CHECK_MSG(sd_ctx_status(ctx) == pc[i].status, "\"%s\": %s, expected %s (%s)",
                      pc[i].text, status_name(sd_ctx_status(ctx)), status_name(pc[i].status),
                      sd_ctx_errmsg(ctx));
        CHECK_MSG(strstr(sd_ctx_errmsg(ctx), pc[i].msg) != NULL, "\"%s\": message \"%s\" lacks "
                  "\"%s\"", pc[i].text, sd_ctx_errmsg(ctx), pc[i].msg);
        if (pc[i].col)
            CHECK_MSG(line == 1 && col == pc[i].col, "\"%s\": position %d:%d, expected 1:%d (%s)",
                      pc[i].text, line, col, pc[i].col, sd_ctx_errmsg(ctx));
        /* a NUL byte inside the given length */
        sd_ctx_free(ctx);
    }
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    CHECK(ctx != NULL);
    if (ctx) {
        sd_expr *e = sd_parse(ctx, "x\0y", 3, NULL);
        CHECK(e == NULL);
        CHECK_MSG(strstr(sd_ctx_errmsg(ctx), "NUL") != NULL, "%s", sd_ctx_errmsg(ctx));
        sd_ctx_free(ctx);
    }
}

/* ------------------------------------------------------------------------ */
/* Deep expressions built through the C API (tests/hostile/api_deep_cmp.c)   */

/* The child half: two similar chains sin(...sin(x + x)...) and
 * sin(...sin(x + y)...) n deep, and two power towers ((x^a)^a...)^a and
 * ((y^a)^a...)^a, then the operations that compare or inspect them from the
 * root down: sd_expr_add (sorts its terms with sd_expr_cmp) and abs() (asks
 * whether the tower is known to be nonnegative).  Exit 0 when everything
 * gives the right answer; a stack overflow kills the process. */
static int deep_api_child(int n)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    if (!ctx) return 2;
    sd_expr *x = sd_expr_sym(ctx, "x"), *y = sd_expr_sym(ctx, "y"), *a = sd_expr_sym(ctx, "a");
    sd_expr *e = x, *f = x, *te = x, *tf = y;
    for (int i = 0; i < n; i++) {
        e = sd_expr_sin(ctx, sd_expr_add(ctx, e, x));
        f = sd_expr_sin(ctx, sd_expr_add(ctx, f, y));
        te = sd_expr_pow(ctx, te, a);
        tf = sd_expr_pow(ctx, tf, a);
    }
    sd_expr *s = sd_expr_add(ctx, e, f), *t = sd_expr_add(ctx, te, tf);
    sd_expr *abs_t = sd_expr_func(ctx, SD_FN_ABS, te);
    int ok = s && t && abs_t && sd_ctx_status(ctx) == SD_OK;
    /* at the bottom 2*x (MUL) < x + y (ADD), and x < y */
    ok = ok && sd_expr_cmp(e, f) < 0 && sd_expr_cmp(f, e) > 0 && sd_expr_cmp(e, e) == 0;
    ok = ok && sd_expr_cmp(te, tf) < 0 && sd_expr_cmp(tf, te) > 0;
    ok = ok && sd_expr_kind(s) == SD_ADD && sd_expr_npairs(s) == 2 &&
         sd_expr_pair_expr(s, 0) == e && sd_expr_pair_expr(s, 1) == f;
    ok = ok && sd_expr_kind(abs_t) == SD_FUNC && sd_expr_fn_arg(abs_t) == te;
    if (!ok) fprintf(stderr, "deep API expressions: wrong result (%s)\n", sd_ctx_errmsg(ctx));
    sd_ctx_free(ctx);
    return ok ? 0 : 1;
}

static char self_exe[1024];

/* sd_expr_cmp used to recurse once per nesting level and overflowed the
 * stack (10^6 levels with the default 8 MiB stack); the comparison and the
 * other builders must work at any depth, here 20000 levels under a 256 KiB
 * stack (which the old recursion exceeded about 20 times over). */
TEST(api_deep_nesting)
{
    char cmd[1200];
    snprintf(cmd, sizeof cmd, "sh -c \"ulimit -s 256 && exec '%s' --deep-api 20000\"", self_exe);
    int rc = sh(cmd);
    CHECK_MSG(rc == 0, "deep expressions through the API under a 256 KiB stack: exit %d", rc);
}

/* Parameter and model names that are macros or keywords of ordinary
 * headers and of gcc's gnu dialect, or the header's own macros: the header
 * must compile after <stdio.h>, <stdlib.h>, <complex.h>, <limits.h>,
 * <float.h>, <errno.h> in c99 and in gnu11 with _GNU_SOURCE, and the
 * renamed members must be usable.  Also: two prefixes differing in case
 * get different include guards, a NAME_REAL defined before the header is
 * an #error, and a model named "_" gets no reserved identifiers. */
static const char *const macro_names[] = {
    "arm_DOF", "arm_REAL", "SYMDYN_GENERATED_ARM_H", "asm", "linux", "unix", "I", "NULL",
    "EOF", "EDOM", "ERANGE", "INT_MAX", "DBL_MAX", "CHAR_BIT", "FLT_EPSILON", "RAND_MAX",
    "EXIT_SUCCESS", "complex", "MAXFLOAT", "SNAN", "EILSEQ", "UINT8_MAX", "HUGE", "stdin"};
#define NMACRO_NAMES (sizeof macro_names / sizeof macro_names[0])

static char *gen_header(const char *model_text, const char *prefix, int use_float)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    /* URDF when it starts with '<', as in tests/fixture.h */
    sd_model *m = model_text[0] == '<' ? sd_model_read_urdf(ctx, "names.urdf", model_text, strlen(model_text))
                                       : sd_model_read(ctx, "names.sdm", model_text, strlen(model_text));
    sd_dynamics *d = m ? sd_model_derive(m, NULL) : NULL;
    sd_codegen_opts o;
    sd_buf b;
    char *out = NULL;
    memset(&o, 0, sizeof o);
    o.prefix = prefix;
    o.use_float = use_float;
    sd_buf_init(&b, ctx);
    CHECK_MSG(d != NULL, "%s", sd_ctx_errmsg(ctx));
    if (d && sd_codegen_c(d, &o, &b) == SD_OK && b.data) out = strdup(b.data);
    CHECK_MSG(out != NULL, "codegen: %s", sd_ctx_errmsg(ctx));
    sd_buf_free(&b);
    sd_dynamics_free(d);
    sd_model_free(m);
    sd_ctx_free(ctx);
    return out;
}

/* Writes hdr to tmpdir/<name>.h and compiles `pre` + #include + `post`
 * with `flags`; returns the compiler's exit code (-1: no compiler). */
static int compile_with(const char *name, const char *hdr, const char *pre, const char *post,
                        const char *flags)
{
    char h[600], c[600], cmd[2400];
    FILE *f;
    if (have_cc < 0) have_cc = sh("cc --version >/dev/null 2>&1") == 0;
    if (!have_cc) return -1;
    snprintf(h, sizeof h, "%s/%s.h", tmpdir, name);
    snprintf(c, sizeof c, "%s/%s.c", tmpdir, name);
    if (hdr) {
        f = fopen(h, "wb");
        if (!f) return 99;
        fputs(hdr, f);
        fclose(f);
    }
    f = fopen(c, "wb");
    if (!f) return 99;
    fprintf(f, "%s\n#include \"%s.h\"\n%s\n", pre, name, post);
    fclose(f);
    snprintf(cmd, sizeof cmd, "cc %s -Wall -Wextra -Werror -c '%s' -o '%s/%s.o' 2>'%s/%s.err'",
             flags, c, tmpdir, name, tmpdir, name);
    return sh(cmd);
}

TEST(generated_names)
{
    static const char *const includes =
        "#include <stdio.h>\n#include <stdlib.h>\n#include <complex.h>\n"
        "#include <limits.h>\n#include <float.h>\n#include <errno.h>\n#include <math.h>\n"
        "#include <stddef.h>\n#include <stdint.h>\n#include <assert.h>";
    char model[4096], use[4096];
    size_t i, n = 0, u = 0;
    char *h;
    int rc;
    n += (size_t)snprintf(model + n, sizeof model - n, "model arm\ncoord q\nparam ");
    u += (size_t)snprintf(use + u, sizeof use - u, "double use_all(void);\ndouble use_all(void)\n{\n"
                          "    arm_params p;\n    arm_default_params(&p);\n    return 0");
    for (i = 0; i < NMACRO_NAMES; i++) {
        n += (size_t)snprintf(model + n, sizeof model - n, "%s%s = %zu", i ? ", " : "",
                              macro_names[i], i + 1);
        u += (size_t)snprintf(use + u, sizeof use - u, " + p.%s_", macro_names[i]);
    }
    n += (size_t)snprintf(model + n, sizeof model - n, "\npoint b mass 1");
    for (i = 0; i < NMACRO_NAMES; i++)
        n += (size_t)snprintf(model + n, sizeof model - n, " + %s", macro_names[i]);
    snprintf(model + n, sizeof model - n, " at cos(q), sin(q), 0\ngravity 0, -9.81, 0\n");
    snprintf(use + u, sizeof use - u, ";\n}\n");
    h = gen_header(model, NULL, 0);
    if (!h) return;
    /* renamed with a trailing '_' and listed as renamed */
    CHECK(strstr(h, "arm_DOF -> arm_DOF_") != NULL && strstr(h, " I -> I_") != NULL);
    rc = compile_with("names", h, includes, use, "-std=c99 -pedantic");
    if (rc >= 0) CHECK_MSG(rc == 0, "c99: the header with macro names does not compile (%s)", tmpdir);
    rc = compile_with("names", NULL, "#define _GNU_SOURCE 1\n#include <stdio.h>\n#include <stdlib.h>\n"
                      "#include <complex.h>\n#include <limits.h>\n#include <float.h>\n"
                      "#include <errno.h>\n#include <math.h>",
                      use, "-std=gnu11");
    if (rc >= 0) CHECK_MSG(rc == 0, "gnu11: the header with macro names does not compile (%s)", tmpdir);
    free(h);

    /* arm and ARM: two guards, both headers in one file */
    {
        char *a = gen_header("coord q\npoint b mass 1 at cos(q), sin(q), 0\n", "arm", 0);
        char *A = gen_header("coord q\npoint b mass 1 at cos(q), sin(q), 0\n", "ARM", 1);
        if (a && A) {
            CHECK(strstr(a, "#ifndef SYMDYN_GENERATED_ARM_H\n") != NULL);
            CHECK(strstr(A, "#ifndef SYMDYN_GENERATED__ARM_H\n") != NULL);
            rc = compile_with("lower", a, "", "", "-std=c99");
            if (rc >= 0) CHECK(rc == 0);
            rc = compile_with("upper", A, "#include \"lower.h\"",
                              "double both(void);\ndouble both(void) { arm_params p; ARM_params P;"
                              " arm_default_params(&p); ARM_default_params(&P);"
                              " return arm_DOF + ARM_DOF; }", "-std=c99");
            if (rc >= 0) CHECK_MSG(rc == 0, "arm.h and ARM.h do not compile together");
            /* NAME_REAL defined before a double header: #error */
            rc = compile_with("lower", NULL, "#define arm_REAL float", "", "-std=c99");
            if (rc >= 0) CHECK_MSG(rc != 0, "#define arm_REAL float before a double header compiled");
        }
        free(a);
        free(A);
    }
    /* a model named "_": prefix m_, nothing reserved */
    h = gen_header("model _\ncoord q\npoint b mass 1 at cos(q), sin(q), 0\n", NULL, 0);
    if (h) {
        CHECK(strstr(h, " __real") == NULL && strstr(h, "typedef m__REAL m__real;") != NULL);
        rc = compile_with("under", h, "", "", "-std=gnu11");
        if (rc >= 0) CHECK(rc == 0);
        free(h);
    }
    /* a URDF <robot name="">: the same prefix m_ */
    h = gen_header("<robot name=\"\"><link name=\"a\"/><link name=\"b\"><inertial><mass value=\"1\"/>"
                   "<origin xyz=\"1 0 0\"/><inertia ixx=\"1\" iyy=\"1\" izz=\"1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/>"
                   "</inertial></link><joint name=\"j\" type=\"continuous\"><parent link=\"a\"/>"
                   "<child link=\"b\"/><axis xyz=\"0 0 1\"/></joint></robot>",
                   NULL, 0);
    if (h) {
        CHECK(strstr(h, " __real") == NULL && strstr(h, "typedef m__REAL m__real;") != NULL);
        rc = compile_with("empty_robot", h, "", "", "-std=gnu11");
        if (rc >= 0) CHECK(rc == 0);
        free(h);
    }
    /* the sincos kernel's integer is a long (16-bit int targets) */
    h = gen_header("coord a b\npoint p mass 1 at cos(a) + cos(a + b), sin(a) + sin(a + b), 0\n"
                   "gravity 0, -9.81, 0\n", "k", 0);
    if (h) {
        CHECK(strstr(h, "const long k = (long)(x * ") != NULL && strstr(h, "(int)(x") == NULL);
        free(h);
    }
}

int main(int argc, char **argv)
{
    if (argc == 3 && strcmp(argv[1], "--deep-api") == 0) return deep_api_child(atoi(argv[2]));
    /* the path of this executable, for the child runs */
    ssize_t nexe = readlink("/proc/self/exe", self_exe, sizeof self_exe - 1);
    if (nexe > 0) self_exe[nexe] = 0;
    else snprintf(self_exe, sizeof self_exe, "%s", argv[0]);
    char tmpl[] = "/tmp/symdyn_hostile_XXXXXX";
    if (!mkdtemp(tmpl)) {
        perror("mkdtemp");
        return 1;
    }
    snprintf(tmpdir, sizeof tmpdir, "%s", tmpl);
    if (!cli()) printf("SYMDYN_CLI not set: CLI halves of the cases skipped\n");
    RUN(parser_cases);
    RUN(catalogue);
    RUN(generated_inputs);
    RUN(api_deep_nesting);
    RUN(generated_names);
    CHECK_MSG(test_rmtree(tmpdir) == 0, "cannot remove %s", tmpdir);
    return TEST_REPORT();
}
