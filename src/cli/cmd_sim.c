/*
 * cmd_sim.c -- `symdyn simulate` and `symdyn linearize` (symdyn/sim.h).
 *
 * Kept apart from main.c so that the derivation commands and these two
 * evolve independently; models, errors and files go through main.c's
 * helpers (src/cli/cli.h), so the behaviour is the same: every output is
 * built in memory and written only after the whole run succeeded, files
 * are replaced atomically.
 */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"

#define MAX_PAIRS 256

static const char simulate_help[] =
    "usage: symdyn simulate [options] MODEL\n"
    "\n"
    "Integrates the model's forward dynamics M qdd = tau - C qd - G - D and prints\n"
    "the motion as CSV (t, each q, each q_dot, T, U, E), with the energy balance\n"
    "E(end) - E(0) = W_tau + W_fric as a summary (stderr when the CSV goes to stdout).\n"
    "\n"
    "options:\n"
    "  --time T         end time in s (default 5)\n"
    "  --step H         RK4 step; the output interval of dopri5 (default 0.001)\n"
    "  --q0 name=value,...   initial coordinates (default 0)\n"
    "  --qd0 name=value,...  initial velocities (name or name_dot; default 0)\n"
    "  --tau name=EXPR,...   input of coordinate name as an expression of t, the\n"
    "                   coordinates, the velocities and the parameters (default 0)\n"
    "  --param name=value,...  parameter values (default: the model's defaults)\n"
    "  --method rk4|dopri5  fixed-step Runge-Kutta 4 (default) or adaptive\n"
    "                   Dormand-Prince 5(4)\n"
    "  --rtol R, --atol A   dopri5 tolerances (default 1e-8, 1e-10)\n"
    "  --csv FILE       write the CSV to FILE (atomically; - for stdout)\n"
    "  --svg FILE       write a plot (coordinates, velocities, energy) to FILE\n"
    "  --max-nodes N    node budget of the expression context (0: no limit)\n"
    "  -h, --help       this help\n"
    "\n"
    "Without --csv and --svg the CSV goes to stdout.  Values are expressions\n"
    "(pi/4, 2*l).\n";

static const char linearize_help[] =
    "usage: symdyn linearize [options] MODEL\n"
    "\n"
    "Linearizes x' = f(x, u), x = (q, q_dot), u = tau about an equilibrium q*\n"
    "(q_dot* = 0) and prints A (2n x 2n) and B (2n x n) as `A[i,j] = expr` lines,\n"
    "symbolic in the parameters (exact where the point is exact, e.g. q = pi).\n"
    "\n"
    "options:\n"
    "  --at name=value,...   the point (unlisted coordinates 0)\n"
    "  --tau name=value,...  the input at the point (default 0); G(q*) + D(q*, 0)\n"
    "                   must equal it\n"
    "  --inputs a,b,... coordinates driven by inputs (default: the actuated ones);\n"
    "                   the other columns of B are 0\n"
    "  --param name=value,...  numeric parameters: A and B as numbers (unlisted\n"
    "                   parameters take their defaults)\n"
    "  --latex          A and B as LaTeX bmatrix equations\n"
    "  --max-nodes N    node budget of the expression context (0: no limit)\n"
    "  -h, --help       this help\n"
    "\n"
    "Above 4 coordinates M^-1 is not inverted symbolically: A and B are then\n"
    "numeric (parameters from --param or their defaults) and a note says so.\n";

void cli_sim_usage(FILE *f)
{
    fprintf(f, "  %-8s %s\n", "simulate", "integrate the motion: CSV and an SVG plot");
    fprintf(f, "  %-8s %s\n", "linearize", "A and B of the linearization about an equilibrium");
}

typedef struct pairs {
    size_t n;
    sd_named_value v[MAX_PAIRS];
} pairs;

/* Splits "a=1,b=sin(t/2)" in place into pairs; commas inside parentheses
 * belong to the value.  Returns 0, or -1 after printing the error. */
static int split_pairs(char *s, const char *opt, pairs *p)
{
    while (*s) {
        char *name = s, *eq, *val;
        int depth = 0;
        for (; *s && !(*s == ',' && depth == 0); s++)
            depth += *s == '(' ? 1 : *s == ')' ? -1 : 0;
        if (*s)
            *s++ = '\0';
        eq = strchr(name, '=');
        if (!eq || eq == name || !eq[1]) {
            error_msg("%s: expected name=value, got '%s'", opt, name);
            return -1;
        }
        *eq = '\0';
        val = eq + 1;
        if (p->n == MAX_PAIRS) {
            error_msg("%s: more than %d values", opt, MAX_PAIRS);
            return -1;
        }
        p->v[p->n].name = name;
        p->v[p->n++].value = val;
    }
    return 0;
}

static int parse_double(const char *s, double *out)
{
    char *end;
    double v;
    if (!s || !*s)
        return 0;
    v = strtod(s, &end);
    if (*end || !isfinite(v))
        return 0;
    *out = v;
    return 1;
}

/* The options of both commands. */
typedef struct sim_args {
    const char *model, *csv, *svg, *method;
    double t_end, h, rtol, atol;
    int latex, has_max_nodes;
    size_t max_nodes;
    pairs q0, qd0, tau, param, at;
    int nparam_given;
    const char *inputs[MAX_PAIRS];
    size_t ninputs;
    char *strings[8]; /* copies of the list arguments (split in place) */
    size_t nstrings;
} sim_args;

static char *dup_arg(sim_args *a, const char *s)
{
    size_t len = strlen(s) + 1;
    char *c;
    if (a->nstrings == sizeof a->strings / sizeof a->strings[0])
        return NULL;
    c = malloc(len);
    if (c) {
        memcpy(c, s, len);
        a->strings[a->nstrings++] = c;
    }
    return c;
}

/* The options of simulate alone (the times and tolerances, the files, the
 * method) at argv[*i]: 1 when it was one (its value taken), 0 when not, -1
 * after a usage error. */
static int simulate_option(int argc, char **argv, int *i, const char *cmd, sim_args *a)
{
    const char *s = argv[*i], *val = NULL;
    int r;
    double *dst = NULL;
    const char **sdst = NULL;
    if ((r = option_value(s, "--time", argc, argv, i, &val)) != 0)
        dst = &a->t_end;
    else if ((r = option_value(s, "--step", argc, argv, i, &val)) != 0)
        dst = &a->h;
    else if ((r = option_value(s, "--rtol", argc, argv, i, &val)) != 0)
        dst = &a->rtol;
    else if ((r = option_value(s, "--atol", argc, argv, i, &val)) != 0)
        dst = &a->atol;
    else if ((r = option_value(s, "--csv", argc, argv, i, &val)) != 0)
        sdst = &a->csv;
    else if ((r = option_value(s, "--svg", argc, argv, i, &val)) != 0)
        sdst = &a->svg;
    else if ((r = option_value(s, "--method", argc, argv, i, &val)) != 0)
        sdst = &a->method;
    if (dst) {
        if (r < 0 || !parse_double(val, dst) || !(*dst > 0)) {
            error_msg("%s needs a positive number\nTry 'symdyn %s --help'.", s, cmd);
            return -1;
        }
        return 1;
    }
    if (sdst) {
        if (r < 0 || !*val) {
            error_msg("%s needs a value\nTry 'symdyn %s --help'.", s, cmd);
            return -1;
        }
        *sdst = val;
        return 1;
    }
    return 0;
}

/* Returns -1 to go on, else the exit code. */
static int parse_sim_args(int argc, char **argv, int lin, sim_args *a)
{
    const char *cmd = argv[1];
    int i, only_positional = 0;
    for (i = 2; i < argc; i++) {
        const char *s = argv[i], *val = NULL;
        int r;
        pairs *list = NULL;
        if (!only_positional && strcmp(s, "--") == 0) {
            only_positional = 1;
            continue;
        }
        if (only_positional || s[0] != '-' || strcmp(s, "-") == 0) {
            if (a->model) {
                error_msg("more than one MODEL ('%s' and '%s')\nTry 'symdyn %s --help'.",
                          a->model, s, cmd);
                return EXIT_USAGE;
            }
            a->model = s;
            continue;
        }
        if (strcmp(s, "-h") == 0 || strcmp(s, "--help") == 0) {
            fputs(lin ? linearize_help : simulate_help, stdout);
            return 0;
        }
        if ((r = option_value(s, "--max-nodes", argc, argv, &i, &val)) != 0) {
            if (r < 0 || !parse_size(val, &a->max_nodes)) {
                error_msg("--max-nodes needs a non-negative integer\nTry 'symdyn %s --help'.",
                          cmd);
                return EXIT_USAGE;
            }
            a->has_max_nodes = 1;
            continue;
        }
        if ((r = option_value(s, "--param", argc, argv, &i, &val)) != 0)
            list = &a->param;
        else if (!lin && (r = option_value(s, "--q0", argc, argv, &i, &val)) != 0)
            list = &a->q0;
        else if (!lin && (r = option_value(s, "--qd0", argc, argv, &i, &val)) != 0)
            list = &a->qd0;
        else if ((r = option_value(s, "--tau", argc, argv, &i, &val)) != 0)
            list = &a->tau;
        else if (lin && (r = option_value(s, "--at", argc, argv, &i, &val)) != 0)
            list = &a->at;
        if (list) {
            char *copy;
            if (r < 0) {
                error_msg("%s needs name=value,...\nTry 'symdyn %s --help'.", s, cmd);
                return EXIT_USAGE;
            }
            copy = dup_arg(a, val);
            if (!copy || split_pairs(copy, s, list) != 0)
                return EXIT_USAGE;
            if (list == &a->param)
                a->nparam_given = 1;
            continue;
        }
        if (lin && strcmp(s, "--latex") == 0) {
            a->latex = 1;
            continue;
        }
        if (lin && (r = option_value(s, "--inputs", argc, argv, &i, &val)) != 0) {
            char *copy = r > 0 ? dup_arg(a, val) : NULL, *tok;
            if (!copy) {
                error_msg("--inputs needs coordinate names\nTry 'symdyn %s --help'.", cmd);
                return EXIT_USAGE;
            }
            for (tok = strtok(copy, ","); tok; tok = strtok(NULL, ",")) {
                if (a->ninputs == MAX_PAIRS)
                    return EXIT_USAGE;
                a->inputs[a->ninputs++] = tok;
            }
            continue;
        }
        if (!lin) {
            int c = simulate_option(argc, argv, &i, cmd, a);
            if (c < 0)
                return EXIT_USAGE;
            if (c > 0)
                continue;
        }
        error_msg("unknown option '%s' for '%s'\nTry 'symdyn %s --help'.", s, cmd, cmd);
        return EXIT_USAGE;
    }
    if (!a->model) {
        error_msg("missing MODEL (a .sdm or .urdf file, or - for stdin)\n"
                  "Try 'symdyn %s --help'.",
                  cmd);
        return EXIT_USAGE;
    }
    if (a->method && strcmp(a->method, "rk4") != 0 && strcmp(a->method, "dopri5") != 0) {
        error_msg("--method must be rk4 or dopri5, not '%s'\nTry 'symdyn %s --help'.",
                  a->method, cmd);
        return EXIT_USAGE;
    }
    return -1;
}

/* Progress on stderr for runs over a second, and only on a terminal. */
typedef struct progress {
    struct timespec start;
    int shown;
} progress;

static double elapsed(const struct timespec *t0)
{
    struct timespec now;
    clock_gettime(CLOCK_MONOTONIC, &now);
    return (double)(now.tv_sec - t0->tv_sec) + 1e-9 * (double)(now.tv_nsec - t0->tv_nsec);
}

static int show_progress(void *ud, double t, double t_end)
{
    progress *p = ud;
    if (elapsed(&p->start) > 1.0) {
        fprintf(stderr, "\rsimulate: t = %.3f of %.3f s (%3.0f%%)", t, t_end,
                100.0 * t / t_end);
        fflush(stderr);
        p->shown = 1;
    }
    return 0;
}

static int do_simulate(const sim_args *a, sd_dynamics *d)
{
    sd_ctx *ctx = d->ctx;
    sd_system_opts so;
    sd_sim_opts o;
    sd_system *sys;
    sd_trajectory *tr = NULL;
    double *q0 = NULL, *qd0 = NULL;
    sd_buf csv, svg, sum;
    progress pr;
    int rc = EXIT_INPUT;
    size_t n = d->n, last;
    const char *csv_path = a->csv ? a->csv : (a->svg ? NULL : "-");

    memset(&so, 0, sizeof so);
    so.nparams = a->param.n;
    so.params = a->param.v;
    so.ntau = a->tau.n;
    so.tau = a->tau.v;
    sd_buf_init(&csv, ctx);
    sd_buf_init(&svg, ctx);
    sd_buf_init(&sum, ctx);
    sys = sd_system_new(d, &so);
    if (!sys) {
        report_ctx_error(ctx, a->model, "simulate");
        goto done;
    }
    q0 = calloc(n ? n : 1, sizeof *q0);
    qd0 = calloc(n ? n : 1, sizeof *qd0);
    if (!q0 || !qd0) {
        error_msg("out of memory");
        goto done;
    }
    if (sd_system_initial_state(sys, a->q0.n, a->q0.v, a->qd0.n, a->qd0.v, q0, qd0) != SD_OK) {
        report_ctx_error(ctx, a->model, "simulate");
        goto done;
    }
    memset(&o, 0, sizeof o);
    o.t_end = a->t_end;
    o.h = a->h;
    o.rtol = a->rtol;
    o.atol = a->atol;
    o.method = a->method && strcmp(a->method, "dopri5") == 0 ? SD_SIM_DOPRI5 : SD_SIM_RK4;
    memset(&pr, 0, sizeof pr);
    if (isatty(STDERR_FILENO)) {
        clock_gettime(CLOCK_MONOTONIC, &pr.start);
        o.progress = show_progress;
        o.progress_ud = &pr;
    }
    if (sd_system_simulate(sys, q0, qd0, &o, &tr) != SD_OK) {
        if (pr.shown)
            fputc('\n', stderr);
        report_ctx_error(ctx, a->model, "simulate");
        goto done;
    }
    if (pr.shown)
        fprintf(stderr, "\r%60s\r", "");
    if ((csv_path && sd_trajectory_csv(tr, &csv) != SD_OK) ||
        (a->svg && sd_trajectory_svg(tr, &svg) != SD_OK)) {
        error_msg("out of memory");
        goto done;
    }
    last = tr->npoints - 1;
    sd_buf_printf(&sum,
                  "%s: %s, %zu steps (%zu rejected), %zu points, t = 0 .. %.9g s\n"
                  "energy: E(0) = %.9g, E(end) = %.9g, change %.6g\n"
                  "work: input W_tau = %.9g, friction W_fric = %.9g, "
                  "balance E(end) - E(0) - W_tau - W_fric = %.3g\n",
                  sd_model_name(d->model), o.method == SD_SIM_DOPRI5 ? "dopri5" : "rk4",
                  tr->nsteps, tr->nrejected, tr->npoints, tr->t[last], tr->E[0], tr->E[last],
                  tr->E[last] - tr->E[0], tr->W_tau[last], tr->W_fric[last],
                  tr->E[last] - tr->E[0] - tr->W_tau[last] - tr->W_fric[last]);
    if (csv.failed || svg.failed || sum.failed) {
        error_msg("out of memory");
        goto done;
    }
    rc = 0;
    if (a->svg)
        rc = write_file(a->svg, svg.data, svg.len);
    if (rc == 0 && csv_path)
        rc = write_file(csv_path, csv.data, csv.len);
    if (rc == 0) {
        if (csv_path && strcmp(csv_path, "-") == 0)
            fputs(sum.data, stderr);
        else
            rc = write_stdout(sum.data, sum.len);
    }
done:
    sd_buf_free(&csv);
    sd_buf_free(&svg);
    sd_buf_free(&sum);
    sd_trajectory_free(tr);
    sd_system_free(sys);
    free(q0);
    free(qd0);
    return rc;
}

static int do_linearize(const sim_args *a, sd_dynamics *d)
{
    sd_ctx *ctx = d->ctx;
    sd_lin_opts lo;
    sd_linearization *lin;
    sd_print_opts po = {a->latex ? SD_FORMAT_LATEX : SD_FORMAT_TEXT};
    sd_buf out;
    int rc = EXIT_INPUT;

    memset(&lo, 0, sizeof lo);
    lo.nat = a->at.n;
    lo.at = a->at.v;
    lo.ntau = a->tau.n;
    lo.tau = a->tau.v;
    lo.ninputs = a->ninputs;
    lo.inputs = a->inputs;
    lo.nparams = a->param.n;
    lo.params = a->param.v;
    lo.numeric = a->nparam_given;
    lin = sd_linearize(d, &lo);
    if (!lin) {
        report_ctx_error(ctx, a->model, "linearize");
        return EXIT_INPUT;
    }
    if (!lin->symbolic && !lo.numeric)
        fprintf(stderr,
                "symdyn: note: %zu coordinates > %d: M is not inverted symbolically; A and B "
                "are numeric, with the parameters' default values\n",
                d->n, SD_LIN_SYMBOLIC_MAX);
    sd_buf_init(&out, ctx);
    if (sd_linearization_print(lin, &po, &out) == SD_OK && !out.failed)
        rc = write_stdout(out.data ? out.data : "", out.len);
    else
        report_ctx_error(ctx, a->model, "linearize");
    sd_buf_free(&out);
    sd_linearization_free(lin);
    return rc;
}

int cli_sim_main(int argc, char **argv)
{
    sim_args a;
    int lin, rc;
    size_t w;
    sd_ctx *ctx = NULL;
    sd_model *m = NULL;
    sd_dynamics *d = NULL;
    sd_derive_opts dopts = {1, 0};

    if (argc < 2)
        return -1;
    if (strcmp(argv[1], "simulate") == 0)
        lin = 0;
    else if (strcmp(argv[1], "linearize") == 0)
        lin = 1;
    else
        return -1;
    memset(&a, 0, sizeof a);
    rc = parse_sim_args(argc, argv, lin, &a);
    if (rc >= 0)
        goto done;
    rc = EXIT_INPUT;
    ctx = sd_ctx_new(NULL, NULL);
    if (!ctx) {
        error_msg("out of memory");
        goto done;
    }
    if (a.has_max_nodes)
        sd_ctx_set_node_budget(ctx, a.max_nodes);
    m = load_model(ctx, a.model);
    if (!m)
        goto done;
    print_model_warnings(m);
    d = sd_model_derive(m, &dopts);
    if (!d) {
        report_ctx_error(ctx, a.model, "derivation failed");
        goto done;
    }
    rc = lin ? do_linearize(&a, d) : do_simulate(&a, d);
done:
    sd_dynamics_free(d);
    sd_model_free(m);
    sd_ctx_free(ctx);
    for (w = 0; w < a.nstrings; w++)
        free(a.strings[w]);
    return rc;
}
