/*
 * main.c -- the symdyn command-line tool.
 *
 *   symdyn <command> [options] MODEL
 *
 * MODEL is a model file (.sdm), a URDF file (.urdf) or "-" for standard
 * input.  Every command builds its whole output in an sd_buf first and writes
 * it only after everything succeeded, so a failing run never leaves partial
 * output behind; `-o FILE` replaces FILE atomically (temporary file in the
 * same directory, then rename).
 *
 * Exit codes: 0 success, 1 input or output error (bad model, failed check,
 * cannot write), 2 usage error.
 *
 * The command line is read by args.c (the tables of commands and options);
 * base and identify run in cmd_ident.c, simulate and linearize in
 * cmd_sim.c.
 *
 * setlocale() is never called: the tool runs in the C locale, so numbers
 * print the same whatever the user's environment says.
 */
/* realpath (-o through a symlink) is XSI: POSIX 2008 with the X/Open part */
#define _XOPEN_SOURCE 700

#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include "cli.h"
#include "cmd_ident.h"
#include "cmd_teach.h"

void usage_error(const char *cmd, const char *fmt, ...)
{
    va_list ap;
    fputs("symdyn: error: ", stderr);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    if (cmd)
        fprintf(stderr, "\nTry 'symdyn %s --help'.\n", cmd);
    else
        fputs("\nTry 'symdyn --help'.\n", stderr);
}

void error_msg(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;
void error_msg(const char *fmt, ...)
{
    va_list ap;
    fputs("symdyn: error: ", stderr);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
}

static const char *status_name(sd_status s)
{
    switch (s) {
    case SD_OK: return "no error";
    case SD_ENOMEM: return "out of memory";
    case SD_EBUDGET: return "node budget exceeded";
    case SD_EOVERFLOW: return "number overflow";
    case SD_EDOMAIN: return "domain error";
    case SD_EPARSE: return "parse error";
    case SD_EINVAL: return "invalid input";
    case SD_EIO: return "input/output error";
    }
    return "error";
}

/* Prints the context's error.  Messages of the readers already carry
 * "path:line:col: error: " (or at least "path: "); anything else gets the
 * tool's own prefix. */
void report_ctx_error(sd_ctx *ctx, const char *path, const char *what)
{
    const char *msg = sd_ctx_errmsg(ctx);
    size_t plen = path ? strlen(path) : 0;
    if (!msg || !*msg) {
        error_msg("%s: %s", what, status_name(sd_ctx_status(ctx)));
        return;
    }
    if (plen && strncmp(msg, path, plen) == 0 && msg[plen] == ':') {
        fprintf(stderr, "%s%s", msg, msg[strlen(msg) - 1] == '\n' ? "" : "\n");
        return;
    }
    if (sd_ctx_status(ctx) == SD_EBUDGET) {
        /* the library's advice names its API (sd_ctx_set_node_budget); a
         * user of the tool raises --max-nodes */
        const char *api = strstr(msg, " (raise it with");
        error_msg("%.*s (raise it with --max-nodes N, 0 for no limit)",
                  api ? (int)(api - msg) : (int)strlen(msg), msg);
        return;
    }
    error_msg("%s", msg);
}

/* ------------------------------------------------------------------------ */
/* Input                                                                     */

/* Returns the model or NULL after printing the error. */
sd_model *load_model(sd_ctx *ctx, const char *path)
{
    sd_model *m = sd_model_load(ctx, path);
    if (!m)
        report_ctx_error(ctx, path, "cannot read the model");
    return m;
}

void print_model_warnings(const sd_model *m)
{
    size_t w;
    for (w = 0; w < sd_model_nwarnings(m); w++)
        fprintf(stderr, "%s\n", sd_model_warning(m, w));
}

/* Refuses identifiers in --gravity: the components are numbers. */
static int no_symbols(void *ud, const char *name, size_t len, sd_expr **out)
{
    (void)ud, (void)name, (void)len, (void)out;
    return 1;
}

/* --gravity X,Y,Z: three constant expressions (1/2, -9.81, pi are fine).
 * 0 on success, else the exit code after printing the error. */
static int apply_gravity(sd_ctx *ctx, sd_model *m, const char *spec)
{
    sd_expr *g[3];
    const char *p = spec;
    sd_parse_opts po;
    int k;
    memset(&po, 0, sizeof po);
    po.resolve = no_symbols;
    for (k = 0; k < 3; k++) {
        const char *comma = strchr(p, ',');
        size_t len = comma ? (size_t)(comma - p) : strlen(p);
        if ((k < 2) != (comma != NULL)) {
            usage_error(NULL, "--gravity needs three numbers X,Y,Z, not '%s'", spec);
            return EXIT_USAGE;
        }
        po.col = (int)(p - spec) + 1;
        g[k] = sd_parse(ctx, p, len, &po);
        if (!g[k] || !sd_expr_is_number(g[k])) {
            const char *why = g[k] ? "not a number" : sd_ctx_errmsg(ctx);
            usage_error(NULL, "--gravity '%s': component %d: %s", spec, k + 1, why);
            return EXIT_USAGE;
        }
        p = comma ? comma + 1 : p + len;
    }
    if (sd_model_set_gravity(m, g) != SD_OK) {
        report_ctx_error(ctx, NULL, "--gravity");
        return EXIT_INPUT;
    }
    return 0;
}

/* --gravity, --add and --strict on the loaded model; 0 or the exit code
 * after printing the error. */
static int adjust_model(sd_ctx *ctx, sd_model *m, const cli_args *o)
{
    size_t i, nw;
    int rc;
    if (o->gravity && (rc = apply_gravity(ctx, m, o->gravity)) != 0)
        return rc;
    for (i = 0; i < o->add.n; i++)
        if (sd_model_read_into(m, o->add.v[i], NULL, 0) != SD_OK) {
            report_ctx_error(ctx, o->add.v[i], "cannot read the model");
            return EXIT_INPUT;
        }
    nw = sd_model_nwarnings(m);
    if (o->strict && nw > 0) {
        print_model_warnings(m);
        error_msg("--strict: %zu warning%s about the model", nw, nw == 1 ? "" : "s");
        return EXIT_INPUT;
    }
    return 0;
}

/* ------------------------------------------------------------------------ */
/* Output                                                                    */

static int write_all(int fd, const char *data, size_t len)
{
    while (len > 0) {
        ssize_t w = write(fd, data, len);
        if (w < 0) {
            if (errno == EINTR)
                continue;
            return -1;
        }
        data += w;
        len -= (size_t)w;
    }
    return 0;
}

int write_stdout(const char *data, size_t len)
{
    if ((len > 0 && fwrite(data, 1, len, stdout) != len) || fflush(stdout) != 0 ||
        ferror(stdout)) {
        error_msg("cannot write standard output: %s", strerror(errno));
        return EXIT_INPUT;
    }
    return 0;
}

/* Writes data to path: a regular file (or a new one) is replaced atomically
 * through .symdyn.<pid>.tmp in the same directory, so an error never leaves a
 * truncated file and the old contents stay until the new ones are complete.
 * Anything else (/dev/stdout, /dev/full, a FIFO) is written directly, since
 * it cannot be renamed over. */
static int write_regular(const char *path, const char *data, size_t len)
{
    struct stat st;
    char *tmp;
    size_t tlen;
    int fd, exists;
    mode_t mode = 0666;

    if (strcmp(path, "-") == 0)
        return write_stdout(data, len);
    exists = stat(path, &st) == 0;
    if (exists && S_ISDIR(st.st_mode)) {
        error_msg("%s: is a directory", path);
        return EXIT_INPUT;
    }
    if (exists && !S_ISREG(st.st_mode)) {
        fd = open(path, O_WRONLY | O_TRUNC);
        if (fd < 0) {
            error_msg("%s: cannot open for writing: %s", path, strerror(errno));
            return EXIT_INPUT;
        }
        if (write_all(fd, data, len) != 0) {
            error_msg("%s: write failed: %s", path, strerror(errno));
            close(fd);
            return EXIT_INPUT;
        }
        if (close(fd) != 0) {
            error_msg("%s: write failed: %s", path, strerror(errno));
            return EXIT_INPUT;
        }
        return 0;
    }
    if (exists)
        mode = st.st_mode & 07777;

    /* the temporary file: a short name in the target's directory, so that
     * an -o name near NAME_MAX (255) still has room */
    tlen = strlen(path) + 32;
    tmp = malloc(tlen);
    if (!tmp) {
        error_msg("out of memory");
        return EXIT_INPUT;
    }
    {
        const char *slash = strrchr(path, '/');
        int dirlen = slash ? (int)(slash - path + 1) : 0;
        snprintf(tmp, tlen, "%.*s.symdyn.%ld.tmp", dirlen, path, (long)getpid());
    }
    fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL, mode);
    if (fd < 0) {
        error_msg("%s: cannot create %s: %s", path, tmp, strerror(errno));
        free(tmp);
        return EXIT_INPUT;
    }
    if (exists)
        (void)fchmod(fd, mode); /* umask applied to open(); keep the old mode */
    if (write_all(fd, data, len) != 0 || fsync(fd) != 0) {
        error_msg("%s: write failed: %s", tmp, strerror(errno));
        close(fd);
        unlink(tmp);
        free(tmp);
        return EXIT_INPUT;
    }
    if (close(fd) != 0) {
        error_msg("%s: write failed: %s", tmp, strerror(errno));
        unlink(tmp);
        free(tmp);
        return EXIT_INPUT;
    }
    if (rename(tmp, path) != 0) {
        error_msg("%s: cannot replace: %s", path, strerror(errno));
        unlink(tmp);
        free(tmp);
        return EXIT_INPUT;
    }
    free(tmp);
    return 0;
}

/* -o link.h replaces the file the link points to, not the link (which
 * rename() would replace by a regular file). */
int write_file(const char *path, const char *data, size_t len)
{
    struct stat st;
    char *resolved = NULL;
    int rc;
    if (strcmp(path, "-") != 0 && lstat(path, &st) == 0 && S_ISLNK(st.st_mode))
        resolved = realpath(path, NULL); /* NULL for a dangling link: written as is */
    rc = write_regular(resolved ? resolved : path, data, len);
    free(resolved);
    return rc;
}

/* ------------------------------------------------------------------------ */
/* Commands                                                                  */

static const char *base_name(const char *path)
{
    const char *s = strrchr(path, '/');
    return s ? s + 1 : path;
}

/* The operation counts and the flash and stack estimates (their model:
 * docs/firmware.md) of every function. */
static void put_stats_table(sd_buf *b, const sd_function_stats *st, size_t nst,
                            const sd_codegen_opts *co)
{
    size_t i, flash = 0;
    int w = 22; /* the fixed functions' width; longer names of optional ones widen it */
    sd_op_counts tot = {0, 0, 0, 0};
    for (i = 0; i < nst; i++)
        if (st[i].name && strlen(st[i].name) + 1 > (size_t)w)
            w = (int)strlen(st[i].name) + 1;
    sd_buf_printf(b, "%-*s %8s %8s %8s %8s %6s %8s %8s\n", w, "function", "add", "mul", "div",
                  "call", "live", "flash", "stack");
    for (i = 0; i < nst; i++) {
        sd_buf_printf(b, "%-*s %8zu %8zu %8zu %8zu %6zu %8zu %8zu\n", w,
                      st[i].name ? st[i].name : "?", st[i].ops.add, st[i].ops.mul, st[i].ops.div,
                      st[i].ops.call, st[i].live, st[i].flash, st[i].stack);
        tot.add += st[i].ops.add;
        tot.mul += st[i].ops.mul;
        tot.div += st[i].ops.div;
        tot.call += st[i].ops.call;
        flash += st[i].flash;
    }
    sd_buf_printf(b, "%-*s %8zu %8zu %8zu %8zu %6s %8zu %8s\n", w, "total", tot.add, tot.mul,
                  tot.div, tot.call, "", flash, "");
    sd_buf_printf(b, "(flash and stack: estimated bytes on a %s, %s, gcc -O2; docs/firmware.md)\n",
                  co->target == SD_TARGET_CORTEX_M0 ? "Cortex-M0" : "Cortex-M4F",
                  co->use_float ? "float" : "double");
}

static size_t dag_size_of(sd_ctx *ctx, size_t n, sd_expr **v)
{
    return v ? sd_expr_dag_size_n(ctx, n, (sd_expr *const *)v) : 0;
}

static int param_used(sd_ctx *ctx, const sd_dynamics *d, sd_expr *p)
{
    size_t i;
    for (i = 0; i < d->n; i++)
        if (d->tau && d->tau[i] && sd_expr_has(ctx, d->tau[i], p))
            return 1;
    return 0;
}

static sd_status cmd_info(sd_dynamics *d, const sd_model *m, const cli_args *o, sd_buf *b)
{
    sd_ctx *ctx = d->ctx;
    size_t n = d->n, i, np = sd_model_nparams(m), nwarn = 0, nn = n * n;
    sd_function_stats st[SD_CODEGEN_NFUNCS];
    sd_codegen_opts copts;
    sd_status s;
    memset(&copts, 0, sizeof copts);
    copts.use_float = o->use_float;
    copts.target = o->target;

    sd_buf_printf(b, "model: %s\n", sd_model_name(m));
    sd_buf_printf(b, "coordinates (%zu):\n", n);
    for (i = 0; i < n; i++)
        sd_buf_printf(b, "  %-20s %-10s %s\n", sd_expr_name(sd_model_q(m, i)),
                      sd_model_coord_kind(m, i) == SD_REVOLUTE ? "revolute" : "prismatic",
                      sd_model_is_actuated(m, i) ? "actuated" : "not actuated");
    sd_buf_printf(b, "parameters (%zu):\n", np);
    for (i = 0; i < np; i++) {
        double v;
        sd_buf_printf(b, "  %s", sd_expr_name(sd_model_param(m, i)));
        if (sd_model_param_default(m, i, &v)) {
            sd_buf_puts(b, " = ");
            sd_buf_put_double(b, v);
        } else {
            sd_buf_puts(b, " (no default)");
        }
        sd_buf_puts(b, "\n");
    }

    sd__cli_info_frames(m, b);
    sd_buf_puts(b, "warnings:\n");
    for (i = 0; i < sd_model_nwarnings(m); i++) {
        sd_buf_printf(b, "  %s\n", sd_model_warning(m, i));
        nwarn++;
    }
    for (i = 0; i < np; i++) {
        sd_expr *p = sd_model_param(m, i);
        if (!param_used(ctx, d, p)) {
            sd_buf_printf(b, "  parameter '%s' does not occur in the equations of motion\n",
                          sd_expr_name(p));
            nwarn++;
        }
    }
    for (i = 0; i < n; i++) {
        if (d->M && d->M[i * n + i] && sd_expr_is_zero(d->M[i * n + i])) {
            sd_buf_printf(b, "  M[%zu,%zu] is 0: the mass matrix is singular\n", i + 1, i + 1);
            nwarn++;
        }
    }
    if (nwarn == 0)
        sd_buf_puts(b, "  (none)\n");

    sd_buf_puts(b, "expression sizes (distinct nodes):\n");
    sd_buf_printf(b, "  %-20s %zu\n", "M", dag_size_of(ctx, nn, d->M));
    sd_buf_printf(b, "  %-20s %zu\n", "C", dag_size_of(ctx, nn, d->C));
    sd_buf_printf(b, "  %-20s %zu\n", "G", dag_size_of(ctx, n, d->G));
    sd_buf_printf(b, "  %-20s %zu\n", "D", dag_size_of(ctx, n, d->D));
    sd_buf_printf(b, "  %-20s %zu\n", "tau", dag_size_of(ctx, n, d->tau));
    sd_buf_printf(b, "  %-20s %zu\n", "context total", sd_ctx_node_count(ctx));

    memset(st, 0, sizeof st);
    s = sd_codegen_stats(d, &copts, st);
    if (s != SD_OK)
        return s;
    sd_buf_puts(b, "operation counts of the generated C code:\n");
    put_stats_table(b, st, SD_CODEGEN_NFUNCS, &copts);
    return sd_ctx_status(ctx);
}

/* Returns 0 (OK printed into b), EXIT_INPUT (failure printed), or -1 for a
 * context error still to be reported. */
static int cmd_check(sd_dynamics *d, sd_buf *b)
{
    int passed = 0;
    sd_buf rep;
    sd_status st;
    sd_buf_init(&rep, d->ctx);
    st = sd_dynamics_check(d, &passed, &rep);
    if (st == SD_OK && !passed)
        fprintf(stderr, "symdyn: error: %s", rep.data ? rep.data : "check failed\n");
    else if (st == SD_OK)
        sd_buf_putn(b, rep.data ? rep.data : "", rep.len);
    sd_buf_free(&rep);
    return st != SD_OK ? -1 : passed ? 0 : EXIT_INPUT;
}

/* 1 (after the error message) when -o names the input itself: the same
 * file, also through a symbolic or hard link (same st_dev and st_ino; for
 * "-" the file standard input is redirected from).  `symdyn c m.sdm -o
 * m.sdm` would otherwise replace the model by the header and exit 0. */
static int output_is_input(const cli_args *o)
{
    struct stat in, out;
    int have_in;
    if (!o->output || strcmp(o->output, "-") == 0 || stat(o->output, &out) != 0)
        return 0; /* a new file cannot be the input */
    if (strcmp(o->model, "-") == 0)
        have_in = fstat(STDIN_FILENO, &in) == 0 && S_ISREG(in.st_mode);
    else
        have_in = stat(o->model, &in) == 0;
    if (!have_in || in.st_dev != out.st_dev || in.st_ino != out.st_ino)
        return 0;
    error_msg("output file '%s' is the input model '%s': refusing to overwrite it", o->output,
              strcmp(o->model, "-") == 0 ? "<stdin>" : o->model);
    return 1;
}

/* `c`: the header into out, and with --stats the table into err. */
static sd_status emit_header(const cli_args *o, const sd_dynamics *d, sd_buf *out, sd_buf *err)
{
    sd_codegen_opts copts;
    sd_status s;
    memset(&copts, 0, sizeof copts);
    copts.prefix = o->prefix;
    copts.use_float = o->use_float;
    copts.libm_trig = o->libm_trig;
    copts.assume_wrapped = o->assume_wrapped;
    copts.target = o->target;
    copts.derivatives = o->derivatives;
    /* "": the leaf frames */
    copts.frames = o->frames ? o->frames : o->kinematics ? "" : NULL;
    copts.regressor = o->regressor;
    copts.max_inline_ops = o->max_inline_ops;
    copts.source = strcmp(o->model, "-") == 0 ? "<stdin>" : base_name(o->model);
    s = sd_codegen_c(d, &copts, out);
    if (s == SD_OK && o->stats) {
        size_t nst = 0;
        sd_function_stats *st = NULL;
        s = sd_codegen_stats_n(d, &copts, 0, NULL, &nst);
        if (s == SD_OK && !(st = calloc(nst, sizeof *st)))
            s = SD_ENOMEM;
        if (s == SD_OK)
            s = sd_codegen_stats_n(d, &copts, nst, st, NULL);
        if (s == SD_OK)
            put_stats_table(err, st, nst, &copts);
        free(st);
    }
    return s;
}

/* The command's output of d into out (stderr's into err).  Returns -1 when
 * out is to be written, with *rc the exit code after that (verify: 1 when
 * the hand derivation is wrong), else the exit code of a run that writes
 * nothing (the error reported). */
static int command_output(const cli_args *o, sd_model *m, sd_dynamics *d, sd_buf *out,
                          sd_buf *err, int *rc)
{
    sd_ctx *ctx = d->ctx;
    sd_status s = SD_OK;
    int r;
    switch (o->cmd->id) {
    case CMD_TEXT:
        s = sd_emit_text(d, out);
        if (s == SD_OK && o->frames)
            s = sd__cli_frames(m, o->frames, 0, out);
        if (s == SD_OK && o->base)
            s = sd__cli_base_emit(m, 0, out);
        break;
    case CMD_LATEX: {
        sd_latex_opts lo = {o->standalone};
        s = o->steps ? sd_emit_latex_steps(d, &lo, out) : sd_emit_latex(d, &lo, out);
        if (s == SD_OK && o->frames)
            s = sd__cli_frames(m, o->frames, 1, out);
        if (s == SD_OK && o->base)
            s = sd__cli_base_emit(m, 1, out);
        break;
    }
    case CMD_C:
        s = emit_header(o, d, out, err);
        break;
    case CMD_INFO:
        s = cmd_info(d, m, o, out);
        break;
    case CMD_VERIFY:
        r = sd_cli_verify(d, o->hand, out);
        if (r > 0 && out->len == 0)
            return r;
        if (r > 0) *rc = r;
        s = r < 0 ? (sd_ctx_status(ctx) != SD_OK ? sd_ctx_status(ctx) : SD_EINVAL) : SD_OK;
        break;
    case CMD_CHECK:
        r = cmd_check(d, out);
        if (r > 0)
            return r;
        s = r < 0 ? sd_ctx_status(ctx) : SD_OK;
        if (r < 0 && s == SD_OK)
            s = SD_EINVAL;
        break;
    case CMD_BASE:
    case CMD_IDENTIFY:
    case CMD_SIMULATE:
    case CMD_LINEARIZE: /* never here: main() dispatches them */
        break;
    }
    if (s == SD_OK && (out->failed || err->failed || sd_ctx_status(ctx) != SD_OK))
        s = sd_ctx_status(ctx) != SD_OK ? sd_ctx_status(ctx) : SD_ENOMEM;
    if (s != SD_OK) {
        report_ctx_error(ctx, o->model, o->cmd->name);
        return EXIT_INPUT;
    }
    return -1;
}

static int run(const cli_args *o)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m = NULL;
    sd_dynamics *d = NULL;
    sd_derive_opts dopts;
    sd_buf out, err;
    int rc = 0, r;

    if (output_is_input(o)) {
        sd_ctx_free(ctx);
        return EXIT_USAGE;
    }
    if (!ctx) {
        error_msg("out of memory");
        return EXIT_INPUT;
    }
    if (o->has_max_nodes)
        sd_ctx_set_node_budget(ctx, o->max_nodes);
    sd_buf_init(&out, ctx);
    sd_buf_init(&err, ctx);

    m = load_model(ctx, o->model);
    if (!m) {
        rc = EXIT_INPUT;
        goto done;
    }
    if ((rc = adjust_model(ctx, m, o)) != 0)
        goto done;
    if (o->cmd->id != CMD_INFO)
        print_model_warnings(m);
    dopts.simplify = 1;
    dopts.compact = (o->cmd->id == CMD_TEXT || o->cmd->id == CMD_LATEX);
    d = sd_model_derive(m, &dopts);
    if (!d) {
        report_ctx_error(ctx, o->model, "derivation failed");
        rc = EXIT_INPUT;
        goto done;
    }
    if ((r = command_output(o, m, d, &out, &err, &rc)) >= 0) {
        rc = r;
        goto done;
    }
    {
        int wrc = o->output ? write_file(o->output, out.data ? out.data : "", out.len)
                            : write_stdout(out.data ? out.data : "", out.len);
        rc = wrc ? wrc : rc; /* verify: 1 when the hand derivation is wrong */
    }
    if (rc == 0 && err.len)
        fwrite(err.data, 1, err.len, stderr);

done:
    sd_buf_free(&out);
    sd_buf_free(&err);
    sd_dynamics_free(d);
    sd_model_free(m);
    sd_ctx_free(ctx);
    return rc;
}

int main(int argc, char **argv)
{
    cli_args o;
    int rc = cli_parse(argc, argv, &o);
    if (rc < 0) {
        switch (o.cmd->id) {
        case CMD_BASE: rc = sd__cli_base(&o); break;
        case CMD_IDENTIFY: rc = sd__cli_identify(&o); break;
        case CMD_SIMULATE:
        case CMD_LINEARIZE: rc = cli_sim_run(&o); break;
        default: rc = run(&o); break;
        }
    }
    /* A full disk or closed pipe on stdout must not pass for success. */
    if (fflush(stdout) != 0 || ferror(stdout)) {
        if (rc == 0)
            fprintf(stderr, "symdyn: error: cannot write standard output: %s\n",
                    strerror(errno));
        rc = rc ? rc : EXIT_INPUT;
    }
    return rc;
}
