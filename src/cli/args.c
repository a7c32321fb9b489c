/*
 * args.c -- the command line of every command: one table of commands, one
 * table of options, one parser that walks them, and the help printed from
 * them.
 *
 * An option is a row: its name (and a one-letter alias), the commands that
 * accept it, how its value is checked and where in cli_args it goes, and
 * its help line.  The same name may have a row per group of commands where
 * the help or the value differs (--float of c and of info), so that each
 * command's help says what the option does there.  Every command's options
 * go through cli_parse, so an unknown option, an option of another command,
 * a missing or bad value and a missing or extra positional argument give
 * the same message whatever the command is.
 */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

#define B(c) (1u << (c))
/* the commands that derive a model's equations and read --gravity, --add */
#define DERIVING (B(CMD_TEXT) | B(CMD_LATEX) | B(CMD_C) | B(CMD_INFO) | B(CMD_CHECK) | B(CMD_VERIFY))
#define EVERY (B(CLI_NCOMMANDS) - 1u)
#define SIM (B(CMD_SIMULATE) | B(CMD_LINEARIZE))

static const cli_command commands[CLI_NCOMMANDS] = {
    {"text", CMD_TEXT, "the energies, M, C, G, D and the equations as plain text", NULL,
     "Large models print shared subexpressions once, first, as w1 = ... lines.\n", NULL, 0},
    {"latex", CMD_LATEX, "the Lagrangian, M, C, G, D and the equations in LaTeX", NULL, NULL, NULL,
     0},
    {"c", CMD_C, "a self-contained C99 header with the dynamics functions", NULL, NULL, NULL, 0},
    {"info", CMD_INFO, "coordinates, parameters, warnings, sizes and operation counts", NULL, NULL,
     NULL, 0},
    {"check", CMD_CHECK, "self-check: Euler-Lagrange residual - tau is 0 and M is symmetric", NULL,
     "Prints a line starting with OK and exits 0 when the check passes; prints\n"
     "the failure to stderr and exits 1 otherwise.\n",
     NULL, 0},
    {"verify", CMD_VERIFY,
     "check a hand derivation HAND (LaTeX or text syntax) against the model's", NULL, NULL,
     "HAND (the file with the hand derivation)", offsetof(cli_args, hand)},
    {"base", CMD_BASE, "standard and base inertial parameters (beta = K pi)",
     "The standard inertial parameters pi of the model (per body about its frame\n"
     "origin: m, mx, my, mz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz; per coordinate Ia, Fv, Fc)\n"
     "and its base parameters beta = K pi, the combinations the dynamics can see,\n"
     "with their groupings and values at the parameters' defaults.\n",
     NULL, NULL, 0},
    {"identify", CMD_IDENTIFY, "least-squares base parameters from measured motion (CSV)",
     "Weighted least-squares estimate of the base parameters (see `symdyn base`)\n"
     "from measured motion.  DATA.csv has a header row naming the columns; per\n"
     "coordinate q: q, q_dot, q_ddot and tau_q (the torque or force of q's\n"
     "equation); other columns are ignored.  Prints each beta with its standard\n"
     "deviation, the relative residual and the condition number of the stacked\n"
     "regressor; data that do not excite every beta are an error (exit 1), never\n"
     "an estimate.\n",
     NULL, "DATA.csv (the measured motion)", offsetof(cli_args, data)},
    {"simulate", CMD_SIMULATE, "integrate the motion: CSV and an SVG plot",
     "Integrates the model's forward dynamics M qdd = tau - C qd - G - D and prints\n"
     "the motion as CSV (t, each q, each q_dot, T, U, E), with the energy balance\n"
     "E(end) - E(0) = W_tau + W_fric as a summary (stderr when the CSV goes to stdout).\n",
     "Without --csv and --svg the CSV goes to stdout.  Values are expressions\n"
     "(pi/4, 2*l).\n",
     NULL, 0},
    {"linearize", CMD_LINEARIZE, "A and B of the linearization about an equilibrium",
     "Linearizes x' = f(x, u), x = (q, q_dot), u = tau about an equilibrium q*\n"
     "(q_dot* = 0) and prints A (2n x 2n) and B (2n x n) as `A[i,j] = expr` lines,\n"
     "symbolic in the parameters (exact where the point is exact, e.g. q = pi).\n",
     "Above 4 coordinates M^-1 is not inverted symbolically: A and B are then\n"
     "numeric (parameters from --param or their defaults) and a note says so.\n",
     NULL, 0},
};

typedef enum opt_kind {
    OPT_HELP,     /* -h, --help: the command's help */
    OPT_FLAG,     /* int, set to 1 */
    OPT_STRING,   /* const char *, not empty (the command checks the rest) */
    OPT_IDENT,    /* const char *, a C identifier */
    OPT_SIZE,     /* size_t in [lo, hi] (hi 0: no limit) */
    OPT_BUDGET,   /* --max-nodes: as OPT_SIZE, and has_max_nodes set */
    OPT_POSITIVE, /* double > 0 */
    OPT_TARGET,   /* int: m4f or m0 as SD_TARGET_* */
    OPT_LIST      /* cli_list: each value appended, in order (at least lo characters) */
} opt_kind;

typedef struct cli_option {
    const char *name;  /* "--output" */
    const char *alias; /* "-o" (also "-oFILE"), or NULL */
    const char *arg;   /* the value as the help names it; NULL for flags */
    unsigned cmds;     /* B(cmd) of every command that accepts this row */
    opt_kind kind;
    size_t off;        /* where in cli_args */
    size_t lo, hi;     /* OPT_SIZE's range (hi 0: none); OPT_LIST: lo, the least length */
    const char *needs; /* the usage error of a missing or bad value: "NAME needs ..." */
    const char *help;  /* lines after the first indented to the help column */
} cli_option;

#define AT(field) offsetof(cli_args, field)

/* In the order each command's help lists them. */
static const cli_option options[] = {
    {"--standalone", NULL, NULL, B(CMD_LATEX), OPT_FLAG, AT(standalone), 0, 0, NULL,
     "a whole document for pdflatex instead of a fragment"},
    {"--steps", NULL, NULL, B(CMD_LATEX), OPT_FLAG, AT(steps), 0, 0, NULL,
     "the derivation step by step, as a lecture derives by hand"},
    {"--frames", NULL, "A,B,...", B(CMD_TEXT) | B(CMD_LATEX), OPT_STRING, AT(frames), 0, 0,
     "a comma-separated list of frame names",
     "also the pose, Jacobian and Jdot qd of these frames"},
    {"--base", NULL, NULL, B(CMD_TEXT), OPT_FLAG, AT(base), 0, 0, NULL,
     "also the standard and base parameters (as `symdyn base`)"},
    {"--base", NULL, NULL, B(CMD_LATEX), OPT_FLAG, AT(base), 0, 0, NULL,
     "also the base parameters beta with their groupings\n(as `symdyn base --latex`)"},
    {"--output", "-o", "FILE", B(CMD_C), OPT_STRING, AT(output), 0, 0, "a file name",
     "write the header to FILE (atomically) instead of stdout"},
    {"--float", NULL, NULL, B(CMD_C), OPT_FLAG, AT(use_float), 0, 0, NULL,
     "use float instead of double (literals with f suffix)"},
    {"--float", NULL, NULL, B(CMD_INFO), OPT_FLAG, AT(use_float), 0, 0, NULL,
     "the flash and stack estimates for float (default double)"},
    {"--prefix", NULL, "NAME", B(CMD_C), OPT_IDENT, AT(prefix), 0, 0,
     "a C identifier ([A-Za-z_][A-Za-z0-9_]*)",
     "prefix of the generated identifiers (default: the model\nname in lower case)"},
    {"--libm-trig", NULL, NULL, B(CMD_C), OPT_FLAG, AT(libm_trig), 0, 0, NULL,
     "sin/cos of the coordinates by <math.h> instead of the\n"
     "header's own sincos kernel (e.g. for -ffast-math builds)"},
    {"--derivatives", NULL, NULL, B(CMD_C), OPT_FLAG, AT(derivatives), 0, 0, NULL,
     "also NAME_inverse_dynamics_derivatives and\n"
     "NAME_forward_dynamics_derivatives (d tau/dq, d tau/dqd,\n"
     "d qdd/dq, d qdd/dqd, M^-1)"},
    {"--assume-wrapped", NULL, NULL, B(CMD_C), OPT_FLAG, AT(assume_wrapped), 0, 0, NULL,
     "promise every angle is in [-2 pi, 2 pi]: the sincos kernel\n"
     "skips its range check and <math.h> fallback (checked by\n"
     "NAME_ASSERT where NDEBUG is not defined)"},
    {"--stats", NULL, NULL, B(CMD_C), OPT_FLAG, AT(stats), 0, 0, NULL,
     "also print the operation counts and the flash and stack\n"
     "estimates (as `info`) to stderr"},
    {"--target", NULL, "m4f|m0", B(CMD_C) | B(CMD_INFO), OPT_TARGET, AT(target), 0, 0,
     "m4f or m0", "the target class of the estimates (default m4f)"},
    {"--frames", NULL, "A,B,...", B(CMD_C), OPT_STRING, AT(frames), 0, 0,
     "a comma-separated list of frame names",
     "also NAME_pose_<frame>, NAME_jacobian_<frame> and\n"
     "NAME_jacobian_dot_qd_<frame> of these frames"},
    {"--kinematics", NULL, NULL, B(CMD_C), OPT_FLAG, AT(kinematics), 0, 0, NULL,
     "the same for the leaf frames (no other frame's parent)"},
    {"--regressor", NULL, NULL, B(CMD_C), OPT_FLAG, AT(regressor), 0, 0, NULL,
     "also NAME_regressor, NAME_regressor_tau0, NAME_std_params,\n"
     "NAME_base_regressor, NAME_base_params (tau = Y pi + tau0)"},
    {"--max-inline-ops", NULL, "N", B(CMD_C), OPT_SIZE, AT(max_inline_ops), 0, 0,
     "a non-negative integer",
     "a function of more than N operations reuses its\n"
     "temporaries (smaller header, same code; default 0: 2500)"},
    {"--latex", NULL, NULL, B(CMD_BASE), OPT_FLAG, AT(latex), 0, 0, NULL,
     "LaTeX (amsmath) instead of text"},
    {"--weights", NULL, "W1,...,Wn", B(CMD_IDENTIFY), OPT_STRING, AT(weights), 0, 0,
     "one positive number per coordinate, comma separated",
     "weight of each coordinate's equation (default 1)"},
    {"--filter", NULL, "H", B(CMD_IDENTIFY), OPT_SIZE, AT(filter), 1, 100000,
     "a half width 1..100000",
     "only t, q and tau_q are needed: q and tau are smoothed by a\n"
     "zero-phase (forward-backward) moving average of H+1\n"
     "samples, q_dot and q_ddot are central differences; t\n"
     "must be uniformly spaced; H+1 rows at each end are dropped"},
    {"--time", NULL, "T", B(CMD_SIMULATE), OPT_POSITIVE, AT(t_end), 0, 0, "a positive number",
     "end time in s (default 5)"},
    {"--step", NULL, "H", B(CMD_SIMULATE), OPT_POSITIVE, AT(h), 0, 0, "a positive number",
     "RK4 step; the output interval of dopri5 (default 0.001)"},
    {"--q0", NULL, "name=value,...", B(CMD_SIMULATE), OPT_LIST, AT(q0), 0, 0, "name=value,...",
     "initial coordinates (default 0)"},
    {"--qd0", NULL, "name=value,...", B(CMD_SIMULATE), OPT_LIST, AT(qd0), 0, 0,
     "name=value,...", "initial velocities (name or name_dot; default 0)"},
    {"--tau", NULL, "name=EXPR,...", B(CMD_SIMULATE), OPT_LIST, AT(tau), 0, 0, "name=value,...",
     "input of coordinate name as an expression of t, the\n"
     "coordinates, the velocities and the parameters (default 0)"},
    {"--at", NULL, "name=value,...", B(CMD_LINEARIZE), OPT_LIST, AT(at), 0, 0, "name=value,...",
     "the point (unlisted coordinates 0)"},
    {"--tau", NULL, "name=value,...", B(CMD_LINEARIZE), OPT_LIST, AT(tau), 0, 0,
     "name=value,...",
     "the input at the point (default 0); G(q*) + D(q*, 0)\nmust equal it"},
    {"--inputs", NULL, "a,b,...", B(CMD_LINEARIZE), OPT_LIST, AT(inputs), 0, 0,
     "coordinate names",
     "coordinates driven by inputs (default: the actuated ones);\n"
     "the other columns of B are 0"},
    {"--param", NULL, "name=value,...", B(CMD_SIMULATE), OPT_LIST, AT(param), 0, 0,
     "name=value,...", "parameter values (default: the model's defaults)"},
    {"--param", NULL, "name=value,...", B(CMD_LINEARIZE), OPT_LIST, AT(param), 0, 0,
     "name=value,...",
     "numeric parameters: A and B as numbers (unlisted\nparameters take their defaults)"},
    {"--latex", NULL, NULL, B(CMD_LINEARIZE), OPT_FLAG, AT(latex), 0, 0, NULL,
     "A and B as LaTeX bmatrix equations"},
    {"--method", NULL, "rk4|dopri5", B(CMD_SIMULATE), OPT_STRING, AT(method), 0, 0, "a value",
     "fixed-step Runge-Kutta 4 (default) or adaptive\nDormand-Prince 5(4)"},
    {"--rtol", NULL, "R", B(CMD_SIMULATE), OPT_POSITIVE, AT(rtol), 0, 0, "a positive number",
     "dopri5's relative tolerance (default 1e-8)"},
    {"--atol", NULL, "A", B(CMD_SIMULATE), OPT_POSITIVE, AT(atol), 0, 0, "a positive number",
     "dopri5's absolute tolerance (default 1e-10)"},
    {"--csv", NULL, "FILE", B(CMD_SIMULATE), OPT_STRING, AT(csv), 0, 0, "a value",
     "write the CSV to FILE (atomically; - for stdout)"},
    {"--svg", NULL, "FILE", B(CMD_SIMULATE), OPT_STRING, AT(svg), 0, 0, "a value",
     "write a plot (coordinates, velocities, energy) to FILE"},
    /* the options of every command come last in each help */
    {"--max-nodes", NULL, "N", EVERY, OPT_BUDGET, AT(max_nodes), 0, 0, "a non-negative integer",
     "node budget of the expression context (0: no limit;\ndefault 20000000)"},
    {"--gravity", NULL, "X,Y,Z", DERIVING, OPT_STRING, AT(gravity), 0, 0, "three numbers X,Y,Z",
     "the gravity vector in m/s^2 (numbers; replaces the model's,\ne.g. a URDF's 0,0,-9.81)"},
    {"--add", NULL, "FILE", DERIVING, OPT_LIST, AT(add), 1, 0, "a model file name",
     "read the statements of the model file FILE into the model\n"
     "(a payload, motor or friction for a URDF robot; repeatable)"},
    {"--strict", NULL, NULL, DERIVING, OPT_FLAG, AT(strict), 0, 0, NULL,
     "refuse a model with warnings (non-physical inertia, ...)"},
    {"--help", "-h", NULL, EVERY, OPT_HELP, 0, 0, 0, NULL, "this help"},
};
#define NOPTIONS (sizeof options / sizeof options[0])

/* The column where the help text of an option starts. */
#define HELP_COLUMN 19

static void print_option(FILE *f, const cli_option *o)
{
    char label[64];
    const char *h;
    int len;
    if (o->alias)
        len = snprintf(label, sizeof label, "%s, %s%s%s", o->alias, o->name, o->arg ? " " : "",
                       o->arg ? o->arg : "");
    else
        len = snprintf(label, sizeof label, "%s%s%s", o->name, o->arg ? " " : "",
                       o->arg ? o->arg : "");
    /* a label too long for the column is followed by two spaces */
    fprintf(f, "  %-*s%s", HELP_COLUMN - 3, label, len <= HELP_COLUMN - 3 ? " " : "  ");
    for (h = o->help; *h; h++) {
        fputc(*h, f);
        if (*h == '\n')
            fprintf(f, "%*s", HELP_COLUMN, "");
    }
    fputc('\n', f);
}

/* The rows of every command in mask, but for those of every command when
 * mask is not all of them (listed once, first). */
static void print_options_of(FILE *f, unsigned mask)
{
    size_t i;
    for (i = 0; i < NOPTIONS; i++)
        if ((options[i].cmds & mask) == mask && (mask == EVERY || options[i].cmds != EVERY) &&
            options[i].kind != OPT_HELP)
            print_option(f, &options[i]);
}

void cli_print_usage(FILE *f)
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
    for (i = 0; i < CLI_NCOMMANDS; i++)
        fprintf(f, "  %-8s %s\n", commands[i].name, commands[i].summary);
    fputs("\noptions of every command:\n", f);
    print_options_of(f, EVERY);
    fputs("  -h, --help       help of the command\n"
          "\noptions of text, latex, c, info, check and verify:\n",
          f);
    print_options_of(f, DERIVING);
    fputs("\n"
          "Exit status: 0 success, 1 bad input or failed output/check, 2 usage error.\n"
          "See `symdyn <command> --help` and man symdyn(1).\n",
          f);
}

static void print_command_help(FILE *f, const cli_command *c)
{
    size_t i;
    int second = c->second != NULL;
    fprintf(f, "usage: symdyn %s [options] MODEL%s%.*s\n\n", c->name, second ? " " : "",
            second ? (int)strcspn(c->second, " ") : 0, second ? c->second : "");
    if (c->about)
        fputs(c->about, f);
    else
        fprintf(f, "%s.\n", c->summary);
    fputs("\noptions:\n", f);
    for (i = 0; i < NOPTIONS; i++)
        if (options[i].cmds & B(c->id))
            print_option(f, &options[i]);
    if (c->epilogue)
        fprintf(f, "\n%s", c->epilogue);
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

/* 1 and *out if s is a non-negative decimal integer that fits size_t. */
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

static int parse_positive(const char *s, double *out)
{
    char *end;
    double v;
    if (!*s)
        return 0;
    v = strtod(s, &end);
    if (*end || !(v > 0) || !isfinite(v))
        return 0;
    *out = v;
    return 1;
}

/* Stores val as row o says.  0, or -1 when the value is not one the row
 * takes. */
static int store(const cli_option *o, const char *val, cli_args *a)
{
    char *at = (char *)a + o->off;
    size_t z;
    switch (o->kind) {
    case OPT_HELP:
        return 0;
    case OPT_FLAG:
        *(int *)(void *)at = 1;
        return 0;
    case OPT_STRING:
    case OPT_IDENT:
        if (!*val || (o->kind == OPT_IDENT && !is_identifier(val)))
            return -1;
        *(const char **)(void *)at = val;
        return 0;
    case OPT_SIZE:
    case OPT_BUDGET:
        if (!parse_size(val, &z) || z < o->lo || (o->hi && z > o->hi))
            return -1;
        *(size_t *)(void *)at = z;
        if (o->kind == OPT_BUDGET)
            a->has_max_nodes = 1;
        return 0;
    case OPT_POSITIVE:
        return parse_positive(val, (double *)(void *)at) ? 0 : -1;
    case OPT_TARGET:
        if (strcmp(val, "m4f") == 0)
            *(int *)(void *)at = SD_TARGET_CORTEX_M4F;
        else if (strcmp(val, "m0") == 0)
            *(int *)(void *)at = SD_TARGET_CORTEX_M0;
        else
            return -1;
        return 0;
    case OPT_LIST: {
        cli_list *l = (cli_list *)(void *)at;
        if (strlen(val) < o->lo || l->n == CLI_LIST_MAX)
            return -1;
        l->v[l->n++] = val;
        return 0;
    }
    }
    return -1;
}

/* The row of a (spelled "--name", "--name=VALUE", "-x" or "-xVALUE") for
 * command c, with *val the attached value or NULL; NULL when no row of c
 * has the name, *known telling whether another command's row has it. */
static const cli_option *find_option(const char *a, cli_cmd c, const char **val, int *known)
{
    size_t i;
    *known = 0;
    for (i = 0; i < NOPTIONS; i++) {
        const cli_option *o = &options[i];
        size_t n = strlen(o->name);
        const char *v = NULL;
        if (strncmp(a, o->name, n) == 0 && (a[n] == '\0' || a[n] == '='))
            v = a[n] == '=' ? a + n + 1 : NULL;
        else if (o->alias && strcmp(a, o->alias) == 0)
            v = NULL;
        else if (o->alias && o->arg && strncmp(a, o->alias, 2) == 0 && a[2] != '-')
            v = a + 2; /* -oFILE */
        else
            continue;
        *known = 1;
        if (o->cmds & B(c)) {
            *val = v;
            return o;
        }
    }
    return NULL;
}

/* The commands that have a row of the option spelled as the len
 * characters of a ("--name" or "-x"), as "c, info". */
static void commands_of(const char *a, int len, char *out, size_t cap)
{
    size_t i, used = 0;
    unsigned mask = 0;
    int k;
    out[0] = '\0';
    for (i = 0; i < NOPTIONS; i++) {
        const char *n = a[1] == '-' ? options[i].name : options[i].alias;
        if (n && strlen(n) == (size_t)len && strncmp(a, n, (size_t)len) == 0)
            mask |= options[i].cmds;
    }
    for (k = 0; k < CLI_NCOMMANDS && used < cap; k++)
        if (mask & B(k))
            used += (size_t)snprintf(out + used, cap - used, "%s%s", used ? ", " : "",
                                     commands[k].name);
}

/* The length of the option's name as spelled in arg: "--name" before any
 * "=VALUE", the two characters of "-x" before an attached value. */
static int spelled(const char *arg)
{
    return arg[1] == '-' ? (int)strcspn(arg, "=") : 2;
}

static int command_line_option(int argc, char **argv, int *i, cli_args *a)
{
    const cli_command *c = a->cmd;
    const char *arg = argv[*i], *val = NULL;
    int known;
    const cli_option *o = find_option(arg, c->id, &val, &known);
    if (!o && known) {
        char owners[128];
        commands_of(arg, spelled(arg), owners, sizeof owners);
        usage_error(c->name, "option '%.*s' is not for '%s' (it is an option of %s)",
                    spelled(arg), arg, c->name, owners);
        return EXIT_USAGE;
    }
    if (!o) {
        usage_error(c->name, "unknown option '%s' for '%s'", arg, c->name);
        return EXIT_USAGE;
    }
    if (o->kind == OPT_HELP) {
        print_command_help(stdout, c);
        return 0;
    }
    if (o->kind == OPT_FLAG && val) {
        usage_error(c->name, "%s takes no value", o->name);
        return EXIT_USAGE;
    }
    if (o->kind != OPT_FLAG && !val) {
        if (*i + 1 >= argc) {
            usage_error(c->name, "%.*s needs %s", spelled(arg), arg, o->needs);
            return EXIT_USAGE;
        }
        val = argv[++*i];
    }
    if (store(o, val, a) != 0) {
        if (o->kind == OPT_LIST && ((const cli_list *)(const void *)((const char *)a + o->off))->n ==
                                       CLI_LIST_MAX)
            usage_error(c->name, "more than %d %s values", CLI_LIST_MAX, o->name);
        else
            usage_error(c->name, "%.*s needs %s", spelled(arg), arg, o->needs);
        return EXIT_USAGE;
    }
    return -1;
}

/* MODEL, then the command's second file if it has one. */
static int positional(const char *arg, cli_args *a)
{
    const cli_command *c = a->cmd;
    const char **second = c->second ? (const char **)(void *)((char *)a + c->second_off) : NULL;
    if (!a->model) {
        a->model = arg;
    } else if (second && !*second) {
        *second = arg;
    } else if (second) {
        usage_error(c->name, "unexpected argument '%s' after MODEL and %.*s", arg,
                    (int)strcspn(c->second, " "), c->second);
        return EXIT_USAGE;
    } else {
        usage_error(c->name, "more than one MODEL ('%s' and '%s')", a->model, arg);
        return EXIT_USAGE;
    }
    return -1;
}

/* argv[1]: the command, or --help, --version.  -1 to go on, else the exit
 * code. */
static int parse_command(int argc, char **argv, cli_args *a)
{
    size_t k;
    if (argc < 2) {
        cli_print_usage(stderr);
        return EXIT_USAGE;
    }
    if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0 ||
        strcmp(argv[1], "help") == 0) {
        cli_print_usage(stdout);
        return 0;
    }
    if (strcmp(argv[1], "--version") == 0) {
        printf("symdyn %s (library %s)\n", SD_VERSION_STRING, sd_version_string());
        return 0;
    }
    for (k = 0; k < CLI_NCOMMANDS; k++)
        if (strcmp(argv[1], commands[k].name) == 0)
            a->cmd = &commands[k];
    if (!a->cmd) {
        if (argv[1][0] == '-')
            usage_error(NULL, "unknown option '%s' (a command comes first)", argv[1]);
        else
            usage_error(NULL, "unknown command '%s'", argv[1]);
        return EXIT_USAGE;
    }
    return -1;
}

int cli_parse(int argc, char **argv, cli_args *a)
{
    const cli_command *c;
    int i, r, only_positional = 0;

    memset(a, 0, sizeof *a);
    if ((r = parse_command(argc, argv, a)) >= 0)
        return r;
    c = a->cmd;
    for (i = 2; i < argc; i++) {
        const char *arg = argv[i];
        if (!only_positional && strcmp(arg, "--") == 0)
            only_positional = 1;
        else if (only_positional || arg[0] != '-' || strcmp(arg, "-") == 0)
            r = positional(arg, a);
        else
            r = command_line_option(argc, argv, &i, a);
        if (r >= 0)
            return r;
    }
    if (!a->model) {
        usage_error(c->name, "missing MODEL (a .sdm or .urdf file, or - for stdin)");
        return EXIT_USAGE;
    }
    if (c->second && !*(const char **)(const void *)((const char *)a + c->second_off)) {
        usage_error(c->name, "missing %s", c->second);
        return EXIT_USAGE;
    }
    return -1;
}
