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

#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"

#define MAX_PAIRS 256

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

/* The options of both commands, the name=value lists split. */
typedef struct sim_args {
    const char *model, *csv, *svg, *method;
    double t_end, h, rtol, atol;
    int latex;
    pairs q0, qd0, tau, param, at;
    int nparam_given;
    const char *inputs[MAX_PAIRS];
    size_t ninputs;
    char *strings[6 * CLI_LIST_MAX]; /* copies of the list arguments (split in place) */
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

/* The lists of the command line into pairs (and --inputs into names).
 * Returns -1 to go on, else the exit code after printing the error. */
static int split_args(const cli_args *c, sim_args *a)
{
    const cli_list *lists[] = {&c->q0, &c->qd0, &c->tau, &c->param, &c->at};
    pairs *into[] = {&a->q0, &a->qd0, &a->tau, &a->param, &a->at};
    const char *names[] = {"--q0", "--qd0", "--tau", "--param", "--at"};
    size_t k, j;
    a->model = c->model;
    a->csv = c->csv;
    a->svg = c->svg;
    a->method = c->method;
    a->t_end = c->t_end;
    a->h = c->h;
    a->rtol = c->rtol;
    a->atol = c->atol;
    a->latex = c->latex;
    a->nparam_given = c->param.n > 0;
    for (k = 0; k < sizeof lists / sizeof lists[0]; k++)
        for (j = 0; j < lists[k]->n; j++) {
            char *copy = dup_arg(a, lists[k]->v[j]);
            if (!copy) {
                error_msg("out of memory");
                return EXIT_INPUT;
            }
            if (split_pairs(copy, names[k], into[k]) != 0)
                return EXIT_USAGE;
        }
    for (j = 0; j < c->inputs.n; j++) {
        char *copy = dup_arg(a, c->inputs.v[j]), *tok;
        if (!copy) {
            error_msg("out of memory");
            return EXIT_INPUT;
        }
        for (tok = strtok(copy, ","); tok; tok = strtok(NULL, ",")) {
            if (a->ninputs == MAX_PAIRS) {
                error_msg("--inputs: more than %d coordinates", MAX_PAIRS);
                return EXIT_USAGE;
            }
            a->inputs[a->ninputs++] = tok;
        }
    }
    if (a->method && strcmp(a->method, "rk4") != 0 && strcmp(a->method, "dopri5") != 0) {
        usage_error(c->cmd->name, "--method must be rk4 or dopri5, not '%s'", a->method);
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

int cli_sim_run(const cli_args *c)
{
    sim_args a;
    int lin = c->cmd->id == CMD_LINEARIZE, rc;
    size_t w;
    sd_ctx *ctx = NULL;
    sd_model *m = NULL;
    sd_dynamics *d = NULL;
    sd_derive_opts dopts = {1, 0};

    memset(&a, 0, sizeof a);
    rc = split_args(c, &a);
    if (rc >= 0)
        goto done;
    rc = EXIT_INPUT;
    ctx = sd_ctx_new(NULL, NULL);
    if (!ctx) {
        error_msg("out of memory");
        goto done;
    }
    if (c->has_max_nodes)
        sd_ctx_set_node_budget(ctx, c->max_nodes);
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
