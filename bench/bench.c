/* bench/bench.c -- symdyn_bench: how long derivation, simplification and C
 * generation take, and how big the results are, over a ladder of models.
 *
 *   symdyn_bench [--runs N] [--max-n N] [--timeout S] [--budget S] [--ops] [--wall]
 *                [--csv] [--root DIR] [extra model files ...]
 *
 * Rows: every model file in examples/lecture (.sdm), examples/arm3.sdm and
 * every .sdm and .urdf file in examples/robots (missing files are reported
 * and skipped); the cases of issue 17, a generic 7-joint chain from the
 * seeded generator of the tests (tests/gen_robot.h) and the 32-joint
 * humanoid examples/robots/large/humanoid32.urdf, with the op counts of
 * every function; N-link planar chains (N = 2..max-n) built through the C
 * model API, once with point masses ("pm") and once with rigid links
 * ("rl"); generated trees of 16, 32, 64 and 128 joints (header bytes and
 * the op counts of every function: how the header grows with the bodies);
 * then any files named on the command line.
 *
 * Every row is measured in a child process (fork) so that its peak RSS
 * (wait4 ru_maxrss) is its own and a row that runs away can be stopped by
 * alarm() without losing the rows before it.  Each timed run uses a fresh
 * context; the time printed is the median of --runs runs (a run longer than
 * one second is not repeated, to keep the whole table under a minute), the
 * code generation's too: each simplified run's dynamics is generated
 * (where simplification is skipped, the one unsimplified run's).
 * Only the public API is used.
 *
 * Then a second table (alone with --commands): what `symdyn text`, `latex`
 * and `check` do (derive with compact forms and emit, or derive and
 * sd_dynamics_check) on the rigid-link chains 2..max-n, CPU time (or wall
 * time with --wall) and peak RSS of each in a process of its own. */
#define _DEFAULT_SOURCE /* wait4, struct rusage */
#include <dirent.h>
#include <errno.h>
#include <stdint.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/time.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "gen_robot.h"
#include "symdyn/symdyn.h"

#define MAX_RUNS 15

typedef enum { SRC_CHAIN_PM, SRC_CHAIN_RL, SRC_FILE, SRC_GEN } row_source;

typedef struct row_spec {
    row_source src;
    int n;              /* chains: number of links; generated robots: joints */
    uint64_t seed;      /* generated robots (tests/gen_robot.h) */
    int zaxes;          /* generated robots: every joint axis replaced by 0 0 1 */
    int tree;           /* generated robots: a tree rather than a chain */
    int timeout;        /* seconds for this row, 0: --timeout */
    int all_ops;        /* print the op counts of every function under the row */
    char path[512];     /* files */
    char label[64];
    int skip_simplify;  /* a smaller chain of the same kind timed out there */
} row_spec;

/* Sent from the child to the parent after every stage, so a row stopped by
 * its alarm still reports what it finished. */
typedef struct row_result {
    int stage;          /* 0 nothing, 1 raw derive, 2 simplified derive, 3 codegen, 4 stats */
    int ncoords;
    double t_raw, t_simp, t_cg; /* seconds */
    int runs_raw, runs_simp;
    size_t nodes, dag_m, dag_c, dag_g;
    size_t header_bytes;
    int cg_on_raw;      /* codegen measured on the unsimplified dynamics */
    sd_function_stats stats[SD_CODEGEN_NFUNCS];
    char fn_names[SD_CODEGEN_NFUNCS][32];
    char error[200];
} row_result;

typedef struct options {
    int runs, max_n, timeout, budget, ops, csv;
    const char *root;
    int commands; /* 1: the command table only, 0: both tables */
} options;

/* Wall time for the budget; the measured intervals use CPU time of the
 * (single-threaded) row process unless --wall, so that other work on a
 * shared machine does not inflate them. */
static int use_wall_clock;

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static double timer_s(void)
{
    struct timespec ts;
    clock_gettime(use_wall_clock ? CLOCK_MONOTONIC : CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* ------------------------------------------------------------------------ */
/* Models through the C API                                                  */

static char *fmt_name(char *buf, size_t cap, const char *stem, int i)
{
    snprintf(buf, cap, "%s%d", stem, i);
    return buf;
}

/* Planar chain in the x-y plane, gravity -g along y, all angles relative.
 * Point masses: mass i at the end of link i.  Rigid links: link i is a body
 * in the frame of joint i with its centre at l_i/2 along x and a symbolic
 * inertia I_i (diagonal, as only Izz matters in the plane). */
static sd_model *build_chain(sd_ctx *ctx, int n, int rigid)
{
    char name[32];
    snprintf(name, sizeof name, "chain%d%s", n, rigid ? "rl" : "pm");
    sd_model *m = sd_model_new(ctx, name);
    if (!m) return NULL;
    sd_expr *g = sd_model_add_param(m, "g", 1, 9.81);
    sd_expr *zero = sd_expr_int(ctx, 0);
    sd_expr *grav[3] = {zero, sd_expr_neg(ctx, g), zero};
    if (sd_model_set_gravity(m, grav) != SD_OK) goto fail;
    sd_expr *angle = zero, *x = zero, *y = zero;
    int frame = -1;
    sd_expr *prev_l = NULL;
    for (int i = 1; i <= n; i++) {
        if (sd_model_add_coord(m, fmt_name(name, sizeof name, "q", i), SD_REVOLUTE) < 0)
            goto fail;
        sd_expr *q = sd_model_q(m, (size_t)(i - 1));
        sd_expr *mi = sd_model_add_param(m, fmt_name(name, sizeof name, "m", i), 1, 1.0);
        sd_expr *li = sd_model_add_param(m, fmt_name(name, sizeof name, "l", i), 1, 0.5);
        if (!rigid) {
            angle = sd_expr_add(ctx, angle, q);
            x = sd_expr_add(ctx, x, sd_expr_mul(ctx, li, sd_expr_cos(ctx, angle)));
            y = sd_expr_add(ctx, y, sd_expr_mul(ctx, li, sd_expr_sin(ctx, angle)));
            sd_expr *pos[3] = {x, y, zero};
            if (sd_model_add_point_mass(m, fmt_name(name, sizeof name, "p", i), mi, pos) != SD_OK)
                goto fail;
        } else {
            sd_expr *Ii = sd_model_add_param(m, fmt_name(name, sizeof name, "I", i), 1, 0.02);
            sd_xform xf[2];
            size_t nx = 0;
            memset(xf, 0, sizeof xf);
            if (prev_l) {
                xf[nx].kind = SD_TRANS_X;
                xf[nx++].amount = prev_l;
            }
            xf[nx].kind = SD_ROT_Z;
            xf[nx++].amount = q;
            frame = sd_model_add_frame(m, fmt_name(name, sizeof name, "f", i), frame, nx, xf);
            if (frame < 0) goto fail;
            sd_expr *com[3] = {sd_expr_div(ctx, li, sd_expr_int(ctx, 2)), zero, zero};
            sd_expr *in[9] = {Ii, zero, zero, zero, Ii, zero, zero, zero, Ii};
            if (sd_model_add_body(m, fmt_name(name, sizeof name, "b", i), frame, mi, com, in) !=
                SD_OK)
                goto fail;
            prev_l = li;
        }
    }
    if (sd_ctx_status(ctx) != SD_OK) goto fail;
    return m;
fail:
    sd_model_free(m);
    return NULL;
}

/* text with every <axis xyz="..."> made "0 0 1" (malloc'd; NULL when out of
 * memory): the same chain without skew axes, to tell their cost from the
 * recursions' own. */
static char *z_axes(const char *text)
{
    static const char key[] = "<axis xyz=\"";
    size_t cap = strlen(text) + 1, len = 0;
    char *out = malloc(cap * 2);
    const char *p = text, *q;
    if (!out) return NULL;
    while ((q = strstr(p, key)) != NULL && strchr(q + sizeof key - 1, '"')) {
        const char *end = strchr(q + sizeof key - 1, '"');
        memcpy(out + len, p, (size_t)(q - p) + sizeof key - 1);
        len += (size_t)(q - p) + sizeof key - 1;
        memcpy(out + len, "0 0 1", 5);
        len += 5;
        p = end;
    }
    strcpy(out + len, p);
    return out;
}

static sd_model *make_model(sd_ctx *ctx, const row_spec *spec)
{
    switch (spec->src) {
    case SRC_CHAIN_PM: return build_chain(ctx, spec->n, 0);
    case SRC_CHAIN_RL: return build_chain(ctx, spec->n, 1);
    case SRC_GEN: {
        gen_robot_spec g = {spec->seed, spec->n, spec->tree, 0};
        size_t len;
        char *text = gen_robot_urdf(&g, &len), *z = text && spec->zaxes ? z_axes(text) : NULL;
        sd_model *m = text && (z || !spec->zaxes)
                          ? sd_model_read_urdf(ctx, spec->label, z ? z : text, z ? strlen(z) : len)
                          : NULL;
        free(text);
        free(z);
        return m;
    }
    default: return sd_model_load(ctx, spec->path);
    }
}

/* ------------------------------------------------------------------------ */
/* One row, in the child                                                     */

static void send(int fd, const row_result *r)
{
    const char *p = (const char *)r;
    size_t left = sizeof *r;
    while (left > 0) {
        ssize_t k = write(fd, p, left);
        if (k < 0) {
            if (errno == EINTR) continue;
            return;
        }
        p += k;
        left -= (size_t)k;
    }
}

static void set_error(row_result *r, const char *what, sd_ctx *ctx)
{
    snprintf(r->error, sizeof r->error, "%s: %s", what, ctx ? sd_ctx_errmsg(ctx) : "no context");
}

/* sd_codegen_c of d into b (initialised by the caller), timed. */
static sd_status codegen_timed(const row_spec *spec, sd_dynamics *d, sd_buf *b, double *secs)
{
    sd_codegen_opts co = {.source = spec->src == SRC_FILE ? spec->path : NULL};
    double t0 = timer_s();
    sd_status st = sd_codegen_c(d, &co, b);
    *secs = timer_s() - t0;
    return st;
}

/* Times `runs` derivations in fresh contexts; keeps the last context, model
 * and dynamics alive in *keep_* when asked.  With cg_out, each run's
 * dynamics is also turned into the header (what `symdyn c` does after the
 * derivation) and *cg_out is the median of those times: one cold run alone
 * measured mostly the first touch of the generator's memory and code. */
static int time_derive(const row_spec *spec, int simplify, int runs, double *t_out, int *runs_out,
                       row_result *r, sd_ctx **keep_ctx, sd_model **keep_m, sd_dynamics **keep_d,
                       double *cg_out)
{
    double t[MAX_RUNS], tc[MAX_RUNS];
    int done = 0, cg_done = 0;
    for (int k = 0; k < runs; k++) {
        sd_ctx *ctx = sd_ctx_new(NULL, NULL);
        if (!ctx) {
            set_error(r, "context", NULL);
            return -1;
        }
        sd_model *m = make_model(ctx, spec);
        if (!m) {
            set_error(r, "model", ctx);
            sd_ctx_free(ctx);
            return -1;
        }
        r->ncoords = (int)sd_model_ncoords(m);
        sd_derive_opts o = {simplify ? SD_SIMPLIFY_ON : SD_SIMPLIFY_OFF, 0};
        double t0 = timer_s();
        sd_dynamics *d = sd_model_derive(m, &o);
        double t1 = timer_s();
        if (!d) {
            set_error(r, simplify ? "derive (simplify)" : "derive", ctx);
            sd_model_free(m);
            sd_ctx_free(ctx);
            return -1;
        }
        t[done++] = t1 - t0;
        if (cg_out) {
            sd_buf b;
            double secs;
            sd_buf_init(&b, ctx);
            sd_status st = codegen_timed(spec, d, &b, &secs);
            sd_buf_free(&b);
            if (st == SD_OK) tc[cg_done++] = secs;
            else sd_ctx_clear_error(ctx); /* run_row's own call reports it */
        }
        int last = (k == runs - 1) || (t1 - t0 > 1.0);
        if (last && keep_ctx) {
            *keep_ctx = ctx;
            *keep_m = m;
            *keep_d = d;
        } else {
            sd_dynamics_free(d);
            sd_model_free(m);
            sd_ctx_free(ctx);
        }
        if (last) break;
    }
    *t_out = median(t, done);
    *runs_out = done;
    if (cg_out) *cg_out = cg_done > 0 ? median(tc, cg_done) : -1.0;
    return 0;
}

static void dag_sizes(sd_dynamics *d, row_result *r)
{
    size_t n = d->n;
    r->dag_m = sd_expr_dag_size_n(d->ctx, n * n, d->M);
    r->dag_c = sd_expr_dag_size_n(d->ctx, n * n, d->C);
    r->dag_g = sd_expr_dag_size_n(d->ctx, n, d->G);
}

static void run_row(const row_spec *spec, const options *opt, int fd)
{
    row_result r;
    memset(&r, 0, sizeof r);
    sd_ctx *ctx = NULL;
    sd_model *m = NULL;
    sd_dynamics *d = NULL;

    double t_cg_runs = -1.0;
    if (time_derive(spec, 0, opt->runs, &r.t_raw, &r.runs_raw, &r, &ctx, &m, &d, NULL) != 0) {
        send(fd, &r);
        return;
    }
    r.stage = 1;
    dag_sizes(d, &r);
    r.nodes = sd_ctx_node_count(ctx);
    send(fd, &r);

    if (!spec->skip_simplify) {
        sd_dynamics_free(d);
        sd_model_free(m);
        sd_ctx_free(ctx);
        ctx = NULL;
        if (time_derive(spec, 1, opt->runs, &r.t_simp, &r.runs_simp, &r, &ctx, &m, &d, &t_cg_runs) != 0) {
            send(fd, &r);
            return;
        }
        r.stage = 2;
        dag_sizes(d, &r);
        r.nodes = sd_ctx_node_count(ctx);
        send(fd, &r);
    } else {
        r.cg_on_raw = 1;
    }

    sd_buf b;
    double secs;
    sd_buf_init(&b, ctx);
    sd_status st = codegen_timed(spec, d, &b, &secs);
    if (st != SD_OK) {
        set_error(&r, "codegen", ctx);
    } else {
        r.t_cg = t_cg_runs >= 0 ? t_cg_runs : secs;
        r.header_bytes = b.len;
        r.nodes = sd_ctx_node_count(ctx);
        r.stage = 3;
        send(fd, &r);
        sd_codegen_opts co = {.source = spec->src == SRC_FILE ? spec->path : NULL};
        if (sd_codegen_stats(d, &co, r.stats) == SD_OK) {
            for (int i = 0; i < SD_CODEGEN_NFUNCS; i++) {
                snprintf(r.fn_names[i], sizeof r.fn_names[i], "%s",
                         r.stats[i].name ? r.stats[i].name : "?");
                r.stats[i].name = NULL; /* a pointer is meaningless in the parent */
            }
            r.stage = 4;
        } else {
            set_error(&r, "stats", ctx);
        }
    }
    send(fd, &r);
    sd_buf_free(&b);
    sd_dynamics_free(d);
    sd_model_free(m);
    sd_ctx_free(ctx);
}

/* Runs the row in a child; returns 0, or 1 if the child was stopped by its
 * alarm (or died) before finishing. */
static int measure(const row_spec *spec, const options *opt, row_result *r, long *rss_kb,
                   int *killed)
{
    int p[2];
    memset(r, 0, sizeof *r);
    *rss_kb = 0;
    *killed = 0;
    if (pipe(p) != 0) {
        snprintf(r->error, sizeof r->error, "pipe: %s", strerror(errno));
        return 1;
    }
    fflush(stdout);
    pid_t pid = fork();
    if (pid < 0) {
        snprintf(r->error, sizeof r->error, "fork: %s", strerror(errno));
        close(p[0]);
        close(p[1]);
        return 1;
    }
    if (pid == 0) {
        close(p[0]);
        alarm((unsigned)(spec->timeout ? spec->timeout : opt->timeout));
        run_row(spec, opt, p[1]);
        close(p[1]);
        _exit(0);
    }
    close(p[1]);
    row_result tmp;
    size_t got = 0;
    for (;;) {
        ssize_t k = read(p[0], (char *)&tmp + got, sizeof tmp - got);
        if (k < 0 && errno == EINTR) continue;
        if (k <= 0) break;
        got += (size_t)k;
        if (got == sizeof tmp) {
            *r = tmp;
            got = 0;
        }
    }
    close(p[0]);
    int status = 0;
    struct rusage ru;
    memset(&ru, 0, sizeof ru);
    while (wait4(pid, &status, 0, &ru) < 0 && errno == EINTR) {
    }
    *rss_kb = ru.ru_maxrss;
    if (WIFSIGNALED(status)) {
        *killed = 1;
        if (!r->error[0])
            snprintf(r->error, sizeof r->error, "%s after %d s",
                     WTERMSIG(status) == SIGALRM ? "timeout" : strsignal(WTERMSIG(status)),
                     spec->timeout ? spec->timeout : opt->timeout);
        return 1;
    }
    return 0;
}

/* ------------------------------------------------------------------------ */
/* Output                                                                    */

static const sd_op_counts *find_ops(const row_result *r, const char *fn)
{
    if (r->stage < 4) return NULL;
    for (int i = 0; i < SD_CODEGEN_NFUNCS; i++)
        if (strcmp(r->fn_names[i], fn) == 0) return &r->stats[i].ops;
    return NULL;
}

static void fmt_time(char *buf, size_t cap, int have, double t)
{
    if (!have) snprintf(buf, cap, "-");
    else if (t < 1e-3) snprintf(buf, cap, "%.0fus", t * 1e6);
    else if (t < 1.0) snprintf(buf, cap, "%.1fms", t * 1e3);
    else snprintf(buf, cap, "%.2fs", t);
}

static void fmt_ops(char *buf, size_t cap, const sd_op_counts *o)
{
    if (!o) snprintf(buf, cap, "-");
    else snprintf(buf, cap, "%zu/%zu/%zu/%zu", o->add, o->mul, o->div, o->call);
}

static void print_header(const options *opt)
{
    if (opt->csv) {
        printf("model,n,derive_s,derive_simplify_s,codegen_s,nodes,dag_M,dag_C,dag_G,"
               "header_bytes,M_add,M_mul,M_div,M_call,ID_add,ID_mul,ID_div,ID_call,"
               "peak_rss_kb,note\n");
        return;
    }
    printf("%-26s %3s %9s %9s %9s %9s %8s %8s %7s %9s %22s %22s %8s  %s\n", "model", "n",
           "derive", "+simplify", "codegen", "nodes", "dag M", "dag C", "dag G", "header B",
           "mass_matrix +/*/div/f", "inverse_dyn +/*/div/f", "rss MB", "note");
}

static void print_row(const row_spec *spec, const options *opt, const row_result *r, long rss_kb)
{
    char traw[16], tsimp[16], tcg[16], om[48], oid[48], note[260];
    fmt_time(traw, sizeof traw, r->stage >= 1, r->t_raw);
    fmt_time(tsimp, sizeof tsimp, r->stage >= 2 && !r->cg_on_raw, r->t_simp);
    fmt_time(tcg, sizeof tcg, r->stage >= 3, r->t_cg);
    const sd_op_counts *m = find_ops(r, "mass_matrix");
    const sd_op_counts *id = find_ops(r, "inverse_dynamics");
    fmt_ops(om, sizeof om, m);
    fmt_ops(oid, sizeof oid, id);
    note[0] = 0;
    if (r->error[0]) snprintf(note, sizeof note, "%s", r->error);
    else if (r->cg_on_raw) snprintf(note, sizeof note, "simplify skipped; codegen unsimplified");
    else if (r->runs_raw == 1 && opt->runs > 1) snprintf(note, sizeof note, "1 run (slow)");
    if (opt->csv) {
        printf("%s,%d,", spec->label, r->ncoords);
        if (r->stage >= 1) printf("%.6f", r->t_raw);
        printf(",");
        if (r->stage >= 2 && !r->cg_on_raw) printf("%.6f", r->t_simp);
        printf(",");
        if (r->stage >= 3) printf("%.6f", r->t_cg);
        printf(",%zu,%zu,%zu,%zu,%zu,", r->nodes, r->dag_m, r->dag_c, r->dag_g, r->header_bytes);
        if (m) printf("%zu,%zu,%zu,%zu,", m->add, m->mul, m->div, m->call);
        else printf(",,,,");
        if (id) printf("%zu,%zu,%zu,%zu,", id->add, id->mul, id->div, id->call);
        else printf(",,,,");
        for (char *c = note; *c; c++)
            if (*c == ',' || *c == '\n') *c = ';';
        printf("%ld,%s\n", rss_kb, note);
        return;
    }
    printf("%-26s %3d %9s %9s %9s %9zu %8zu %8zu %7zu %9zu %22s %22s %8.1f  %s\n", spec->label,
           r->ncoords, traw, tsimp, tcg, r->nodes, r->dag_m, r->dag_c, r->dag_g, r->header_bytes,
           om, oid, (double)rss_kb / 1024.0, note);
    if ((opt->ops || spec->all_ops) && r->stage >= 4) {
        for (int i = 0; i < SD_CODEGEN_NFUNCS; i++) {
            const sd_op_counts *o = &r->stats[i].ops;
            printf("    %-22s add %6zu  mul %6zu  div %4zu  call %4zu\n", r->fn_names[i], o->add,
                   o->mul, o->div, o->call);
        }
    }
    fflush(stdout);
}

/* ------------------------------------------------------------------------ */
/* Files                                                                     */

static int file_exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

static int ends_with(const char *s, const char *suffix)
{
    size_t a = strlen(s), b = strlen(suffix);
    return a >= b && strcmp(s + a - b, suffix) == 0;
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* The files of dir ending in one of the suffixes, sorted by name (readdir
 * order is the file system's, not ours). */
static int list_dir(const char *dir, const char *suf1, const char *suf2, char ***out)
{
    DIR *dp = opendir(dir);
    *out = NULL;
    if (!dp) return -1;
    char **v = NULL;
    int n = 0, cap = 0;
    struct dirent *de;
    while ((de = readdir(dp)) != NULL) {
        if (!(ends_with(de->d_name, suf1) || (suf2 && ends_with(de->d_name, suf2)))) continue;
        if (n == cap) {
            cap = cap ? cap * 2 : 16;
            char **nv = realloc(v, (size_t)cap * sizeof *v);
            if (!nv) break;
            v = nv;
        }
        size_t len = strlen(dir) + strlen(de->d_name) + 2;
        v[n] = malloc(len);
        if (!v[n]) break;
        snprintf(v[n], len, "%s/%s", dir, de->d_name);
        n++;
    }
    closedir(dp);
    if (n > 1) qsort(v, (size_t)n, sizeof *v, cmp_str);
    *out = v;
    return n;
}

static const char *base_name(const char *p)
{
    const char *s = strrchr(p, '/');
    return s ? s + 1 : p;
}

/* ------------------------------------------------------------------------ */
/* The commands: text, latex, check                                          */

/* What `symdyn text`, `latex` and `check` do, through the API: derive (with
 * the compact forms for text and latex), then emit or check.  1 on success. */
static int run_command(int n, int cmd)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m = ctx ? build_chain(ctx, n, 1) : NULL;
    sd_derive_opts o = {1, cmd != 2};
    sd_dynamics *d = m ? sd_model_derive(m, &o) : NULL;
    sd_buf b;
    int ok = 0, passed = 0;
    if (d) {
        sd_buf_init(&b, ctx);
        if (cmd == 0) ok = sd_emit_text(d, &b) == SD_OK;
        else if (cmd == 1) ok = sd_emit_latex(d, NULL, &b) == SD_OK;
        else ok = sd_dynamics_check(d, &passed, &b) == SD_OK && passed;
        sd_buf_free(&b);
    }
    sd_dynamics_free(d);
    sd_model_free(m);
    sd_ctx_free(ctx);
    return ok;
}

/* CPU time (user + system; wall time with --wall) and peak RSS of one
 * command in a child of its own; the time is negative when it failed or ran
 * out of its --timeout. */
static double measure_command(int n, int cmd, const options *opt, long *rss_kb)
{
    double t0 = now_s();
    int status = 0;
    struct rusage ru;
    *rss_kb = 0;
    fflush(stdout);
    pid_t pid = fork();
    if (pid < 0) return -1;
    if (pid == 0) {
        alarm((unsigned)opt->timeout);
        _exit(run_command(n, cmd) ? 0 : 1);
    }
    memset(&ru, 0, sizeof ru);
    while (wait4(pid, &status, 0, &ru) < 0 && errno == EINTR) {
    }
    *rss_kb = ru.ru_maxrss;
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return -1;
    if (use_wall_clock) return now_s() - t0;
    return (double)ru.ru_utime.tv_sec + 1e-6 * (double)ru.ru_utime.tv_usec +
           (double)ru.ru_stime.tv_sec + 1e-6 * (double)ru.ru_stime.tv_usec;
}

/* text, latex and check on the planar chains of rigid links, 2..max-n links
 * (issue 11, item 10: each must stay under 10 s and 1 GB at 20 links). */
static int command_table(const options *opt)
{
    int failures = 0;
    if (opt->csv) printf("model,text_s,text_rss_kb,latex_s,latex_rss_kb,check_s,check_rss_kb\n");
    else printf("\n%-14s %10s %10s %10s %10s %10s %10s\n", "commands", "text s", "text MB",
                "latex s", "latex MB", "check s", "check MB");
    for (int n = 2; n <= opt->max_n; n++) {
        char label[32];
        snprintf(label, sizeof label, "chain%d-rl", n);
        printf(opt->csv ? "%s" : "%-14s", label);
        for (int c = 0; c < 3; c++) {
            long rss;
            double t = measure_command(n, c, opt, &rss);
            if (t < 0) failures++;
            if (opt->csv) printf(",%.3f,%ld", t, rss);
            else if (t < 0) printf(" %10s %10.1f", "failed", (double)rss / 1024);
            else printf(" %10.2f %10.1f", t, (double)rss / 1024);
        }
        printf("\n");
    }
    if (!opt->csv)
        printf("commands: %s time and peak RSS of each command in a process of its own "
               "(derive + emit or check, as the CLI)\n", use_wall_clock ? "wall-clock" : "CPU");
    return failures;
}

/* ------------------------------------------------------------------------ */

static void usage(void)
{
    fprintf(stderr,
            "usage: symdyn_bench [--runs N] [--max-n N] [--timeout S] [--budget S] [--ops]\n"
            "                    [--csv] [--wall] [--commands] [--root DIR] [model files ...]\n"
            "  --runs N     timed runs per measurement, median printed (default 3)\n"
            "  --max-n N    largest planar chain (default 20)\n"
            "  --timeout S  seconds allowed per row (default 6)\n"
            "  --budget S   seconds for the whole table; later rows are skipped (default 50)\n"
            "  --ops        op counts of every generated function\n"
            "  --csv        comma-separated output\n"
            "  --wall       wall-clock times (default: CPU time of the row process)\n"
            "  --commands   only the table of text, latex and check on rigid-link chains\n"
            "               (printed after the main table otherwise; --timeout per command)\n"
            "  --root DIR   source tree with examples/ (default: . or the build's source dir)\n");
}

typedef struct bench_state {
    const options *opt;
    double t_start;
    int skip_simp_pm, skip_simp_rl;
    int skip_chain_pm, skip_chain_rl;
    int skip_trees;     /* a smaller tree ran out of time */
    int failures;
} bench_state;

static void do_row(bench_state *bs, row_spec *spec)
{
    const options *opt = bs->opt;
    if (now_s() - bs->t_start > opt->budget) {
        if (opt->csv) printf("%s,,,,,,,,,,,,,,,,,,,skipped (time budget)\n", spec->label);
        else printf("%-26s     skipped: the --budget of %d s is used up\n", spec->label,
                    opt->budget);
        return;
    }
    if (spec->src == SRC_CHAIN_PM) spec->skip_simplify = bs->skip_simp_pm;
    if (spec->src == SRC_CHAIN_RL) spec->skip_simplify = bs->skip_simp_rl;
    row_result r;
    long rss;
    int killed;
    double t0 = now_s();
    measure(spec, opt, &r, &rss, &killed);
    double elapsed = now_s() - t0;
    print_row(spec, opt, &r, rss);
    /* A chain row that took half its timeout predicts a timeout for the
     * next size: drop the simplified derivation first, then the kind. */
    if (spec->src == SRC_GEN) {
        bs->skip_trees |= spec->tree && killed;
        if (r.error[0] && !killed) bs->failures++;
        return;
    }
    if (!killed && spec->src != SRC_FILE && elapsed > 0.5 * opt->timeout) {
        int *simp = spec->src == SRC_CHAIN_PM ? &bs->skip_simp_pm : &bs->skip_simp_rl;
        int *chain = spec->src == SRC_CHAIN_PM ? &bs->skip_chain_pm : &bs->skip_chain_rl;
        if (spec->skip_simplify) *chain = 1;
        else *simp = 1;
    }
    if (r.error[0] && !killed) bs->failures++;
    if (killed) {
        /* A chain that ran out of time in the simplifier will not do better
         * with one more link: measure only the raw derivation from now on,
         * and stop that too once it times out. */
        int *simp = spec->src == SRC_CHAIN_PM ? &bs->skip_simp_pm : &bs->skip_simp_rl;
        int *chain = spec->src == SRC_CHAIN_PM ? &bs->skip_chain_pm : &bs->skip_chain_rl;
        if (spec->src != SRC_FILE) {
            if (r.stage >= 1 && !spec->skip_simplify) *simp = 1;
            else *chain = 1;
        }
    }
}

/* Identification rows (issue 15): time to build the regressor and the base
 * parameters, their sizes (distinct nodes of Y and of Y_b's columns), and
 * ns per numeric evaluation of Y_b through sd_base_eval (the interpreter,
 * not generated code: the header's regressor functions are not there
 * yet).  Printed after the main table, never part of a timed test. */
static void bench_ident(const options *opt)
{
    static const char *const files[] = {"examples/robots/puma560.sdm", "examples/robots/kuka_iiwa.urdf"};
    if (opt->csv) return;
    printf("\n%-26s %3s %5s %5s %10s %10s %9s %9s %12s\n", "identification", "n", "nstd", "nbase",
           "regressor", "base", "Y nodes", "Yb nodes", "Yb eval ns");
    for (size_t f = 0; f < sizeof files / sizeof *files; f++) {
        char path[1200];
        snprintf(path, sizeof path, "%s/%s", opt->root, files[f]);
        sd_ctx *ctx = sd_ctx_new(NULL, NULL);
        double t0 = timer_s();
        sd_model *m = sd_model_load(ctx, path);
        sd_regressor *r = m ? sd_model_regressor(m, NULL) : NULL;
        double t1 = timer_s();
        sd_base *b = r ? sd_regressor_base(r, NULL) : NULL;
        double t2 = timer_s();
        if (b) {
            size_t n = r->n, nb = b->nbase, ny = 0, nyb;
            sd_expr **cols = malloc(n * nb * sizeof *cols);
            double q[64], qd[64], qdd[64], *Yb = malloc(n * nb * sizeof *Yb), t3, t4;
            int reps = 200;
            for (size_t i = 0; i < n; i++)
                for (size_t j = 0; j < nb; j++) cols[i * nb + j] = r->Y[i * r->nstd + b->cols[j]];
            ny = sd_expr_dag_size_n(ctx, n * r->nstd, r->Y);
            nyb = sd_expr_dag_size_n(ctx, n * nb, cols);
            for (size_t i = 0; i < n; i++) q[i] = 0.1 * (double)i, qd[i] = 0.2, qdd[i] = -0.3;
            t3 = timer_s();
            for (int k = 0; k < reps; k++) sd_base_eval(b, NULL, q, qd, qdd, Yb, NULL);
            t4 = timer_s();
            printf("%-26s %3zu %5zu %5zu %8.3f s %8.3f s %9zu %9zu %12.0f\n", base_name(files[f]), n,
                   r->nstd, nb, t1 - t0, t2 - t1, ny, nyb, (t4 - t3) / reps * 1e9);
            free(cols), free(Yb);
        } else {
            printf("%-26s     %s\n", base_name(files[f]), sd_ctx_errmsg(ctx));
        }
        sd_base_free(b);
        sd_regressor_free(r);
        sd_model_free(m);
        sd_ctx_free(ctx);
    }
}

/* Derivation of everything a controller and an identification need, for
 * the arms (issue 15's bar: the Panda < 0.5 s), as `symdyn c --frames (all)
 * --regressor` derives it: M, C, G, D, inverse dynamics (sd_model_derive
 * with simplification), the poses, Jacobians and Jdot qd of all frames in
 * both forms the header chooses from (normal form and DAG), the regressor
 * as built (the form the header emits) and the base parameters, in one
 * fresh context; CPU time of each stage and the total (median of --runs). */
static void bench_everything(const options *opt)
{
    static const char *const files[] = {"examples/robots/puma560.sdm", "examples/robots/kuka_iiwa.urdf",
                                        "examples/robots/panda.sdm"};
    if (opt->csv) return;
    printf("\n%-26s %3s %7s %10s %10s %10s %10s %10s\n", "derive everything", "n", "frames", "dynamics",
           "kinematics", "regressor", "base", "total");
    for (size_t f = 0; f < sizeof files / sizeof *files; f++) {
        char path[1200];
        double t[MAX_RUNS][5];
        double med[5];
        size_t n = 0, nf = 0;
        int ok = 1, runs = opt->runs;
        snprintf(path, sizeof path, "%s/%s", opt->root, files[f]);
        for (int run = 0; run < runs && ok; run++) {
            sd_ctx *ctx = sd_ctx_new(NULL, NULL);
            sd_derive_opts dopts;
            double t0 = timer_s(), t1, t2, t3, t4;
            sd_model *m = sd_model_load(ctx, path);
            sd_dynamics *d;
            sd_kinematics *k = NULL;
            sd_regressor *r = NULL;
            sd_base *b = NULL;
            memset(&dopts, 0, sizeof dopts);
            dopts.simplify = 1;
            d = m ? sd_model_derive(m, &dopts) : NULL;
            t1 = timer_s();
            if (d) k = sd_model_kinematics(m, NULL);
            if (k) {
                sd_kinematics_opts dag = {1};
                sd_kinematics_free(sd_model_kinematics(m, &dag));
            }
            t2 = timer_s();
            if (k) {
                sd_regressor_opts as_built = {1};
                r = sd_model_regressor(m, &as_built);
            }
            t3 = timer_s();
            if (r) b = sd_regressor_base(r, NULL);
            t4 = timer_s();
            if (!b) {
                printf("%-26s     %s\n", base_name(files[f]), sd_ctx_errmsg(ctx));
                ok = 0;
            } else {
                n = k->n, nf = k->nframes;
                t[run][0] = t1 - t0, t[run][1] = t2 - t1, t[run][2] = t3 - t2, t[run][3] = t4 - t3;
                t[run][4] = t4 - t0;
            }
            sd_base_free(b);
            sd_regressor_free(r);
            sd_kinematics_free(k);
            sd_dynamics_free(d);
            sd_model_free(m);
            sd_ctx_free(ctx);
            if (ok && t[run][4] > 1.0) runs = run + 1; /* a slow one is not repeated */
        }
        if (!ok) continue;
        for (int c = 0; c < 5; c++) {
            double v[MAX_RUNS];
            for (int run = 0; run < runs; run++) v[run] = t[run][c];
            med[c] = median(v, runs);
        }
        printf("%-26s %3zu %7zu %8.3f s %8.3f s %8.3f s %8.3f s %8.3f s\n", base_name(files[f]), n, nf,
               med[0], med[1], med[2], med[3], med[4]);
    }
}

int main(int argc, char **argv)
{
    options opt = {3, 20, 6, 50, 0, 0, NULL, 0};
    int first_file = argc;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (strcmp(a, "--runs") == 0 && i + 1 < argc) opt.runs = atoi(argv[++i]);
        else if (strcmp(a, "--max-n") == 0 && i + 1 < argc) opt.max_n = atoi(argv[++i]);
        else if (strcmp(a, "--timeout") == 0 && i + 1 < argc) opt.timeout = atoi(argv[++i]);
        else if (strcmp(a, "--budget") == 0 && i + 1 < argc) opt.budget = atoi(argv[++i]);
        else if (strcmp(a, "--root") == 0 && i + 1 < argc) opt.root = argv[++i];
        else if (strcmp(a, "--ops") == 0) opt.ops = 1;
        else if (strcmp(a, "--csv") == 0) opt.csv = 1;
        else if (strcmp(a, "--wall") == 0) use_wall_clock = 1;
        else if (strcmp(a, "--commands") == 0) opt.commands = 1;
        else if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            usage();
            return 0;
        } else if (a[0] == '-' && a[1] == '-') {
            usage();
            return 2;
        } else {
            first_file = i;
            break;
        }
    }
    if (opt.runs < 1) opt.runs = 1;
    if (opt.runs > MAX_RUNS) opt.runs = MAX_RUNS;
    if (opt.timeout < 1) opt.timeout = 1;
    if (!opt.root) {
        opt.root = ".";
#ifdef SYMDYN_SOURCE_DIR
        struct stat st;
        if (stat("examples", &st) != 0) opt.root = SYMDYN_SOURCE_DIR;
#endif
    }

    bench_state bs = {&opt, now_s(), 0, 0, 0, 0, 0, 0};
    if (opt.commands) return command_table(&opt) ? 1 : 0;
    if (!opt.csv)
        printf("symdyn %s benchmark: median of %d run(s), fresh context each, %s time; "
               "per-row timeout %d s\n\n", sd_version_string(), opt.runs,
               use_wall_clock ? "wall-clock" : "CPU", opt.timeout);
    print_header(&opt);

    /* Files of the source tree, in a fixed order. */
    char dir[600], path[700];
    const char *dirs[][3] = {{"examples/lecture", ".sdm", NULL},
                             {"examples/robots", ".sdm", ".urdf"}};
    for (int k = 0; k < 3; k++) {
        char **files = NULL;
        int nf;
        if (k == 1) {
            snprintf(path, sizeof path, "%s/examples/arm3.sdm", opt.root);
            if (!file_exists(path)) {
                printf("%-26s     missing, skipped\n", "examples/arm3.sdm");
                continue;
            }
            files = malloc(sizeof *files);
            if (!files) continue;
            files[0] = strdup(path);
            nf = files[0] ? 1 : 0;
        } else {
            int di = k == 0 ? 0 : 1;
            snprintf(dir, sizeof dir, "%s/%s", opt.root, dirs[di][0]);
            nf = list_dir(dir, dirs[di][1], dirs[di][2], &files);
            if (nf <= 0) {
                printf("%-26s     %s, skipped\n", dirs[di][0],
                       nf < 0 ? "missing" : "no model files");
                free(files);
                continue;
            }
        }
        for (int i = 0; i < nf; i++) {
            row_spec spec;
            memset(&spec, 0, sizeof spec);
            spec.src = SRC_FILE;
            snprintf(spec.path, sizeof spec.path, "%s", files[i]);
            snprintf(spec.label, sizeof spec.label, "%s", base_name(files[i]));
            do_row(&bs, &spec);
            free(files[i]);
        }
        free(files);
    }
    /* Issue 17: a generic 7-joint chain as CAD exports it (tests/gen_robot.h,
     * seed 7, all revolute; once more with every axis along z) and the
     * 32-joint humanoid tree, with the op counts of every function. */
    {
        row_spec spec;
        memset(&spec, 0, sizeof spec);
        spec.src = SRC_GEN;
        spec.n = 7;
        spec.seed = 7;
        spec.all_ops = 1;
        snprintf(spec.label, sizeof spec.label, "gen_robot 7 7 (generic)");
        do_row(&bs, &spec);
        spec.zaxes = 1;
        snprintf(spec.label, sizeof spec.label, "gen_robot 7 7 (z axes)");
        do_row(&bs, &spec);
        spec.zaxes = 0;
        memset(&spec, 0, sizeof spec);
        spec.src = SRC_FILE;
        spec.all_ops = 1;
        snprintf(spec.path, sizeof spec.path, "%s/examples/robots/large/humanoid32.urdf", opt.root);
        snprintf(spec.label, sizeof spec.label, "humanoid32.urdf");
        if (file_exists(spec.path)) do_row(&bs, &spec);
        else printf("%-26s     missing, skipped\n", spec.label);
    }
    for (int kind = 0; kind < 2; kind++) {
        for (int n = 2; n <= opt.max_n; n++) {
            row_spec spec;
            memset(&spec, 0, sizeof spec);
            spec.src = kind == 0 ? SRC_CHAIN_PM : SRC_CHAIN_RL;
            spec.n = n;
            snprintf(spec.label, sizeof spec.label, "chain%d-%s", n, kind == 0 ? "pm" : "rl");
            if ((kind == 0 && bs.skip_chain_pm) || (kind == 1 && bs.skip_chain_rl)) {
                if (!opt.csv) printf("%-26s     skipped: a smaller chain was too slow\n", spec.label);
                continue;
            }
            do_row(&bs, &spec);
        }
    }

    /* Issue 17: generated trees (seed 3, as tests/codegen.cmake's
     * gen_tree64), for the growth of the header with the bodies; each has
     * ten times the row timeout (64 joints: about 15 s of CPU), and the
     * ladder stops at the first that runs out of it. */
    for (int n = 16; n <= 128; n *= 2) {
        row_spec spec;
        memset(&spec, 0, sizeof spec);
        spec.src = SRC_GEN;
        spec.n = n;
        spec.seed = 3;
        spec.tree = 1;
        spec.all_ops = 1;
        spec.timeout = 10 * opt.timeout;
        snprintf(spec.label, sizeof spec.label, "gen_robot 3 %d tree", n);
        if (bs.skip_trees) {
            if (!opt.csv) printf("%-26s     skipped: a smaller tree was too slow\n", spec.label);
            continue;
        }
        do_row(&bs, &spec);
    }

    for (int i = first_file; i < argc; i++) {
        row_spec spec;
        memset(&spec, 0, sizeof spec);
        spec.src = SRC_FILE;
        snprintf(spec.path, sizeof spec.path, "%s", argv[i]);
        snprintf(spec.label, sizeof spec.label, "%s", base_name(argv[i]));
        if (!file_exists(spec.path)) {
            printf("%-26s     missing, skipped\n", spec.label);
            continue;
        }
        do_row(&bs, &spec);
    }
    bench_ident(&opt);
    bench_everything(&opt);
    if (!opt.csv)
        printf("\ntotal %.1f s; times: derive = sd_model_derive without simplification, "
               "+simplify = with it,\ncodegen = sd_codegen_c of the simplified dynamics; ops "
               "from sd_codegen_stats; rss = peak of the row's process\n",
               now_s() - bs.t_start);
    bs.failures += command_table(&opt);
    return bs.failures ? 1 : 0;
}
