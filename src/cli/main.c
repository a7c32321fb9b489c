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
 * setlocale() is never called: the tool runs in the C locale, so numbers
 * print the same whatever the user's environment says.
 */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include "cli/cmd_ident.h"
#include "symdyn/symdyn.h"

enum { EXIT_INPUT = 1, EXIT_USAGE = 2 };

/* Largest model accepted on standard input (files go through the reader,
 * which has its own limits). */
#define STDIN_MAX ((size_t)64 << 20)

typedef enum cmd_id { CMD_TEXT, CMD_LATEX, CMD_C, CMD_INFO, CMD_CHECK, CMD_BASE, CMD_IDENTIFY } cmd_id;

typedef struct command {
    const char *name;
    cmd_id id;
    const char *summary;
    const char *help; /* options of the command, one per line */
} command;

static const command commands[] = {
    {"text", CMD_TEXT, "the energies, M, C, G, D and the equations as plain text",
     "  --frames A,B,... also the pose, Jacobian and Jdot qd of these frames\n"},
    {"latex", CMD_LATEX, "the Lagrangian, M, C, G, D and the equations in LaTeX",
     "  --standalone     a whole document for pdflatex instead of a fragment\n"
     "  --frames A,B,... also the pose, Jacobian and Jdot qd of these frames\n"},
    {"c", CMD_C, "a self-contained C99 header with the dynamics functions",
     "  -o, --output FILE  write the header to FILE (atomically) instead of stdout\n"
     "  --float          use float instead of double (literals with f suffix)\n"
     "  --prefix NAME    prefix of the generated identifiers (default: the model\n"
     "                   name in lower case)\n"
     "  --libm-trig      sin/cos of the coordinates by <math.h> instead of the\n"
     "                   header's own sincos kernel (e.g. for -ffast-math builds)\n"
     "  --stats          also print the operation-count table (as `info`) to stderr\n"},
    {"info", CMD_INFO, "coordinates, parameters, warnings, sizes and operation counts",
     ""},
    {"check", CMD_CHECK,
     "self-check: Euler-Lagrange residual - tau is 0 and M is symmetric", ""},
    /* parsed and run by cmd_ident.c (dispatched in main) */
    {"base", CMD_BASE, "standard and base inertial parameters (beta = K pi)", ""},
    {"identify", CMD_IDENTIFY, "least-squares base parameters from measured motion (CSV)", ""},
};
#define NCOMMANDS (sizeof commands / sizeof commands[0])

typedef struct options {
    const command *cmd;
    const char *model;
    const char *output;
    const char *prefix;
    const char *frames; /* --frames of text/latex */
    int standalone, use_float, libm_trig, stats;
    int has_max_nodes;
    size_t max_nodes;
} options;

static void print_usage(FILE *f)
{
    size_t i;
    fputs("usage: symdyn <command> [options] MODEL\n"
          "       symdyn --help | --version\n"
          "\n"
          "Derives the equations of motion M(q) qdd + C(q,qd) qd + G(q) + D = tau of a\n"
          "model symbolically (Euler-Lagrange) and prints them.  MODEL is a model file\n"
          "(.sdm), a URDF file (.urdf) or '-' for standard input.\n"
          "\n"
          "commands:\n",
          f);
    for (i = 0; i < NCOMMANDS; i++)
        fprintf(f, "  %-8s %s\n", commands[i].name, commands[i].summary);
    fputs("\n"
          "options of every command:\n"
          "  --max-nodes N    node budget of the expression context (0: no limit;\n"
          "                   default 20000000)\n"
          "  -h, --help       help of the command\n"
          "\n"
          "Exit status: 0 success, 1 bad input or failed output/check, 2 usage error.\n"
          "See `symdyn <command> --help` and man symdyn(1).\n",
          f);
}

static void print_command_help(FILE *f, const command *c)
{
    fprintf(f, "usage: symdyn %s [options] MODEL\n\n%s.\n\noptions:\n%s", c->name, c->summary,
            c->help);
    fputs("  --max-nodes N    node budget of the expression context (0: no limit)\n"
          "  -h, --help       this help\n",
          f);
    if (c->id == CMD_CHECK)
        fputs("\nPrints a line starting with OK and exits 0 when the check passes; prints\n"
              "the failure to stderr and exits 1 otherwise.\n",
              f);
    if (c->id == CMD_TEXT)
        fputs("\nLarge models print shared subexpressions once, first, as w1 = ... lines.\n", f);
}

static void usage_error(const command *c, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
static void usage_error(const command *c, const char *fmt, ...)
{
    va_list ap;
    fputs("symdyn: error: ", stderr);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    if (c)
        fprintf(stderr, "\nTry 'symdyn %s --help'.\n", c->name);
    else
        fputs("\nTry 'symdyn --help'.\n", stderr);
}

static void error_msg(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;
static void error_msg(const char *fmt, ...)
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
static void report_ctx_error(sd_ctx *ctx, const char *path, const char *what)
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
    error_msg("%s%s%s", msg, sd_ctx_status(ctx) == SD_EBUDGET ? " (raise --max-nodes)" : "",
              "");
}

static int is_identifier(const char *s)
{
    size_t i;
    if (!s || !*s)
        return 0;
    for (i = 0; s[i]; i++) {
        char ch = s[i];
        int alpha = (ch >= 'A' && ch <= 'Z') || (ch >= 'a' && ch <= 'z') || ch == '_';
        int digit = ch >= '0' && ch <= '9';
        if (!alpha && !(digit && i > 0))
            return 0;
    }
    return 1;
}

static int parse_size(const char *s, size_t *out)
{
    size_t v = 0;
    if (!s || !*s)
        return 0;
    for (; *s; s++) {
        unsigned d;
        if (*s < '0' || *s > '9')
            return 0;
        d = (unsigned)(*s - '0');
        if (v > (SIZE_MAX - d) / 10)
            return 0;
        v = v * 10 + d;
    }
    *out = v;
    return 1;
}

/* The value of an option given as "--name VALUE" or "--name=VALUE".
 * Returns 1 with *val set, 0 if arg is not this option, -1 if the value is
 * missing. */
static int option_value(const char *arg, const char *name, int argc, char **argv, int *i,
                        const char **val)
{
    size_t n = strlen(name);
    if (strncmp(arg, name, n) != 0)
        return 0;
    if (arg[n] == '=') {
        *val = arg + n + 1;
        return 1;
    }
    if (arg[n] != '\0')
        return 0;
    if (*i + 1 >= argc)
        return -1;
    *val = argv[++*i];
    return 1;
}

/* Returns -1 to go on, else the exit code. */
static int parse_args(int argc, char **argv, options *o)
{
    const command *c = NULL;
    size_t k;
    int i, only_positional = 0;

    memset(o, 0, sizeof *o);
    if (argc < 2) {
        print_usage(stderr);
        return EXIT_USAGE;
    }
    if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0 ||
        strcmp(argv[1], "help") == 0) {
        print_usage(stdout);
        return 0;
    }
    if (strcmp(argv[1], "--version") == 0) {
        printf("symdyn %s (library %s)\n", SD_VERSION_STRING, sd_version_string());
        return 0;
    }
    for (k = 0; k < NCOMMANDS; k++)
        if (strcmp(argv[1], commands[k].name) == 0)
            c = &commands[k];
    if (!c) {
        if (argv[1][0] == '-')
            usage_error(NULL, "unknown option '%s' (a command comes first)", argv[1]);
        else
            usage_error(NULL, "unknown command '%s'", argv[1]);
        return EXIT_USAGE;
    }
    o->cmd = c;

    for (i = 2; i < argc; i++) {
        const char *a = argv[i], *val = NULL;
        int r;
        if (only_positional || a[0] != '-' || strcmp(a, "-") == 0) {
            if (o->model) {
                usage_error(c, "more than one MODEL ('%s' and '%s')", o->model, a);
                return EXIT_USAGE;
            }
            o->model = a;
            continue;
        }
        if (strcmp(a, "--") == 0) {
            only_positional = 1;
            continue;
        }
        if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
            print_command_help(stdout, c);
            return 0;
        }
        if ((r = option_value(a, "--max-nodes", argc, argv, &i, &val)) != 0) {
            if (r < 0 || !parse_size(val, &o->max_nodes)) {
                usage_error(c, "--max-nodes needs a non-negative integer");
                return EXIT_USAGE;
            }
            o->has_max_nodes = 1;
            continue;
        }
        if ((c->id == CMD_TEXT || c->id == CMD_LATEX) &&
            (r = option_value(a, "--frames", argc, argv, &i, &val)) != 0) {
            if (r < 0 || !*val) {
                usage_error(c, "--frames needs a comma-separated list of frame names");
                return EXIT_USAGE;
            }
            o->frames = val;
            continue;
        }
        if (c->id == CMD_LATEX && strcmp(a, "--standalone") == 0) {
            o->standalone = 1;
            continue;
        }
        if (c->id == CMD_C) {
            if (strcmp(a, "--float") == 0) {
                o->use_float = 1;
                continue;
            }
            if (strcmp(a, "--stats") == 0) {
                o->stats = 1;
                continue;
            }
            if (strcmp(a, "--libm-trig") == 0) {
                o->libm_trig = 1;
                continue;
            }
            if ((r = option_value(a, "--prefix", argc, argv, &i, &val)) != 0) {
                if (r < 0 || !is_identifier(val)) {
                    usage_error(c, "--prefix needs a C identifier ([A-Za-z_][A-Za-z0-9_]*)");
                    return EXIT_USAGE;
                }
                o->prefix = val;
                continue;
            }
            if (strncmp(a, "-o", 2) == 0 && a[2] != '\0' && a[2] != '-') {
                o->output = a + 2;
                continue;
            }
            if ((r = option_value(a, "-o", argc, argv, &i, &val)) != 0 ||
                (r = option_value(a, "--output", argc, argv, &i, &val)) != 0) {
                if (r < 0 || !*val) {
                    usage_error(c, "%s needs a file name", a);
                    return EXIT_USAGE;
                }
                o->output = val;
                continue;
            }
        }
        usage_error(c, "unknown option '%s' for '%s'", a, c->name);
        return EXIT_USAGE;
    }
    if (!o->model) {
        usage_error(c, "missing MODEL (a .sdm or .urdf file, or - for stdin)");
        return EXIT_USAGE;
    }
    return -1;
}

/* ------------------------------------------------------------------------ */
/* Input                                                                     */

static char *read_stdin(size_t *len_out)
{
    size_t len = 0, cap = 0;
    char *buf = NULL;
    for (;;) {
        size_t got;
        if (cap - len < 4096) {
            size_t ncap = cap ? cap * 2 : 65536;
            char *nb;
            if (ncap > STDIN_MAX + 4096) {
                free(buf);
                error_msg("-: input larger than %zu bytes", STDIN_MAX);
                return NULL;
            }
            nb = realloc(buf, ncap);
            if (!nb) {
                free(buf);
                error_msg("-: out of memory reading standard input");
                return NULL;
            }
            buf = nb;
            cap = ncap;
        }
        got = fread(buf + len, 1, cap - len - 1, stdin);
        len += got;
        if (got == 0) {
            if (ferror(stdin)) {
                free(buf);
                error_msg("-: cannot read standard input: %s", strerror(errno));
                return NULL;
            }
            break;
        }
    }
    buf[len] = '\0';
    *len_out = len;
    return buf;
}

/* URDF on standard input is recognised by its first character. */
static int looks_like_xml(const char *s, size_t len)
{
    size_t i = 0;
    if (len >= 3 && (unsigned char)s[0] == 0xEF && (unsigned char)s[1] == 0xBB &&
        (unsigned char)s[2] == 0xBF)
        i = 3;
    while (i < len && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r' || s[i] == '\n'))
        i++;
    return i < len && s[i] == '<';
}

/* Returns the model or NULL after printing the error. */
static sd_model *load_model(sd_ctx *ctx, const char *path)
{
    sd_model *m;
    if (strcmp(path, "-") == 0) {
        size_t len = 0;
        char *text = read_stdin(&len);
        if (!text)
            return NULL;
        if (looks_like_xml(text, len))
            m = sd_model_read_urdf(ctx, "-", text, len);
        else
            m = sd_model_read(ctx, "-", text, len);
        free(text);
    } else {
        m = sd_model_load(ctx, path);
    }
    if (!m)
        report_ctx_error(ctx, path, "cannot read the model");
    return m;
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

static int write_stdout(const char *data, size_t len)
{
    if ((len > 0 && fwrite(data, 1, len, stdout) != len) || fflush(stdout) != 0 ||
        ferror(stdout)) {
        error_msg("cannot write standard output: %s", strerror(errno));
        return EXIT_INPUT;
    }
    return 0;
}

/* Writes data to path: a regular file (or a new one) is replaced atomically
 * through path.tmp.<pid> in the same directory, so an error never leaves a
 * truncated file and the old contents stay until the new ones are complete.
 * Anything else (/dev/stdout, /dev/full, a FIFO) is written directly, since
 * it cannot be renamed over. */
static int write_file(const char *path, const char *data, size_t len)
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

    tlen = strlen(path) + 32;
    tmp = malloc(tlen);
    if (!tmp) {
        error_msg("out of memory");
        return EXIT_INPUT;
    }
    snprintf(tmp, tlen, "%s.tmp.%ld", path, (long)getpid());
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

/* ------------------------------------------------------------------------ */
/* Commands                                                                  */

static const char *base_name(const char *path)
{
    const char *s = strrchr(path, '/');
    return s ? s + 1 : path;
}

static void put_stats_table(sd_buf *b, const sd_function_stats *st)
{
    size_t i;
    sd_op_counts tot = {0, 0, 0, 0};
    sd_buf_printf(b, "%-22s %8s %8s %8s %8s\n", "function", "add", "mul", "div", "call");
    for (i = 0; i < SD_CODEGEN_NFUNCS; i++) {
        sd_buf_printf(b, "%-22s %8zu %8zu %8zu %8zu\n", st[i].name ? st[i].name : "?",
                      st[i].ops.add, st[i].ops.mul, st[i].ops.div, st[i].ops.call);
        tot.add += st[i].ops.add;
        tot.mul += st[i].ops.mul;
        tot.div += st[i].ops.div;
        tot.call += st[i].ops.call;
    }
    sd_buf_printf(b, "%-22s %8zu %8zu %8zu %8zu\n", "total", tot.add, tot.mul, tot.div,
                  tot.call);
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

static sd_status cmd_info(sd_dynamics *d, const sd_model *m, sd_buf *b)
{
    sd_ctx *ctx = d->ctx;
    size_t n = d->n, i, np = sd_model_nparams(m), nwarn = 0, nn = n * n;
    sd_function_stats st[SD_CODEGEN_NFUNCS];
    sd_codegen_opts copts = {NULL, 0, NULL, 0};
    sd_status s;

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
    put_stats_table(b, st);
    return sd_ctx_status(ctx);
}

/* Returns 0 (OK printed into b), EXIT_INPUT (failure printed), or -1 for a
 * context error still to be reported. */
static int cmd_check(sd_dynamics *d, const sd_model *m, sd_buf *b)
{
    sd_ctx *ctx = d->ctx;
    size_t n = d->n, i, j;
    for (i = 0; i < n; i++) {
        sd_expr *r = sd_dynamics_el_residual(d, i);
        sd_expr *diff = sd_expr_normal(ctx, sd_expr_sub(ctx, r, d->tau[i]));
        if (!diff)
            return -1;
        if (!sd_expr_is_zero(diff)) {
            sd_buf txt;
            sd_buf_init(&txt, ctx);
            sd_print_text(&txt, diff);
            fprintf(stderr,
                    "symdyn: error: check failed: %s: el_residual - tau of coordinate %s "
                    "is not 0 but %.400s%s\n",
                    sd_model_name(m), sd_expr_name(d->q[i]),
                    txt.data && !txt.failed ? txt.data : "(unprintable)",
                    txt.len > 400 ? "..." : "");
            sd_buf_free(&txt);
            return EXIT_INPUT;
        }
    }
    for (i = 0; i < n; i++)
        for (j = i + 1; j < n; j++) {
            sd_expr *a = d->M[i * n + j], *c = d->M[j * n + i];
            int eq = a == c ? 1 : sd_expr_equal(ctx, a, c);
            if (eq < 0)
                return -1;
            if (!eq) {
                fprintf(stderr,
                        "symdyn: error: check failed: %s: M is not symmetric: "
                        "M[%zu,%zu] != M[%zu,%zu]\n",
                        sd_model_name(m), i + 1, j + 1, j + 1, i + 1);
                return EXIT_INPUT;
            }
        }
    sd_buf_printf(b,
                  "OK: %s: %zu coordinate%s, Euler-Lagrange residual - tau = 0 for each, "
                  "M symmetric\n",
                  sd_model_name(m), n, n == 1 ? "" : "s");
    return sd_ctx_status(ctx) == SD_OK ? 0 : -1;
}

static int run(const options *o)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m = NULL;
    sd_dynamics *d = NULL;
    sd_derive_opts dopts;
    sd_buf out, err;
    int rc = 0, have_err = 0;
    sd_status s = SD_OK;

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
    if (o->cmd->id != CMD_INFO) {
        size_t w;
        for (w = 0; w < sd_model_nwarnings(m); w++)
            fprintf(stderr, "%s\n", sd_model_warning(m, w));
    }
    dopts.simplify = 1;
    dopts.compact = (o->cmd->id == CMD_TEXT || o->cmd->id == CMD_LATEX);
    d = sd_model_derive(m, &dopts);
    if (!d) {
        report_ctx_error(ctx, o->model, "derivation failed");
        rc = EXIT_INPUT;
        goto done;
    }

    switch (o->cmd->id) {
    case CMD_TEXT:
        s = sd_emit_text(d, &out);
        if (s == SD_OK && o->frames)
            s = sd__cli_frames(m, o->frames, 0, &out);
        break;
    case CMD_LATEX:
        s = sd_emit_latex(d, o->standalone, &out);
        if (s == SD_OK && o->frames)
            s = sd__cli_frames(m, o->frames, 1, &out);
        break;
    case CMD_C: {
        sd_codegen_opts copts;
        memset(&copts, 0, sizeof copts);
        copts.prefix = o->prefix;
        copts.use_float = o->use_float;
        copts.libm_trig = o->libm_trig;
        copts.source = strcmp(o->model, "-") == 0 ? "<stdin>" : base_name(o->model);
        s = sd_codegen_c(d, &copts, &out);
        if (s == SD_OK && o->stats) {
            sd_function_stats st[SD_CODEGEN_NFUNCS];
            memset(st, 0, sizeof st);
            s = sd_codegen_stats(d, &copts, st);
            if (s == SD_OK) {
                put_stats_table(&err, st);
                have_err = 1;
            }
        }
        break;
    }
    case CMD_INFO:
        s = cmd_info(d, m, &out);
        break;
    case CMD_CHECK: {
        int r = cmd_check(d, m, &out);
        if (r > 0) {
            rc = r;
            goto done;
        }
        s = r < 0 ? sd_ctx_status(ctx) : SD_OK;
        if (r < 0 && s == SD_OK)
            s = SD_EINVAL;
        break;
    }
    case CMD_BASE:
    case CMD_IDENTIFY: /* never here: main() dispatches them */
        break;
    }
    if (s == SD_OK && (out.failed || err.failed || sd_ctx_status(ctx) != SD_OK))
        s = sd_ctx_status(ctx) != SD_OK ? sd_ctx_status(ctx) : SD_ENOMEM;
    if (s != SD_OK) {
        report_ctx_error(ctx, o->model, o->cmd->name);
        rc = EXIT_INPUT;
        goto done;
    }

    if (o->output)
        rc = write_file(o->output, out.data ? out.data : "", out.len);
    else
        rc = write_stdout(out.data ? out.data : "", out.len);
    if (rc == 0 && have_err)
        fwrite(err.data ? err.data : "", 1, err.len, stderr);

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
    options o;
    int rc;
    if (argc > 1 && strcmp(argv[1], "base") == 0)
        rc = sd__cli_base(argc, argv);
    else if (argc > 1 && strcmp(argv[1], "identify") == 0)
        rc = sd__cli_identify(argc, argv);
    else if ((rc = parse_args(argc, argv, &o)) < 0)
        rc = run(&o);
    /* A full disk or closed pipe on stdout must not pass for success. */
    if (fflush(stdout) != 0 || ferror(stdout)) {
        if (rc == 0)
            fprintf(stderr, "symdyn: error: cannot write standard output: %s\n",
                    strerror(errno));
        rc = rc ? rc : EXIT_INPUT;
    }
    return rc;
}
