/*
 * src/cli/cli.h -- helpers of main.c shared with the other command files
 * of the tool (cmd_sim.c, cmd_ident.c), so that every command reads models, reports
 * errors and writes files the same way.
 */
#ifndef SD_CLI_H
#define SD_CLI_H

#include <stdio.h>

#include "symdyn/symdyn.h"

enum { EXIT_INPUT = 1, EXIT_USAGE = 2 };

void error_msg(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;
/* "symdyn: error: ...", then where the help of cmd (NULL: the tool's) is. */
void usage_error(const char *cmd, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
void report_ctx_error(sd_ctx *ctx, const char *path, const char *what);
sd_model *load_model(sd_ctx *ctx, const char *path);
/* The model's warnings, one a line, to stderr. */
void print_model_warnings(const sd_model *m);
int write_file(const char *path, const char *data, size_t len);
int write_stdout(const char *data, size_t len);

/* ------------------------------------------------------------------------ */
/* The command line (args.c: the tables of commands and options)           */

typedef enum cli_cmd {
    CMD_TEXT, CMD_LATEX, CMD_C, CMD_INFO, CMD_CHECK, CMD_VERIFY, CMD_BASE, CMD_IDENTIFY,
    CMD_SIMULATE, CMD_LINEARIZE
} cli_cmd;
enum { CLI_NCOMMANDS = CMD_LINEARIZE + 1 };

typedef struct cli_command {
    const char *name;
    cli_cmd id;
    const char *summary;  /* its line in `symdyn --help` */
    const char *about;    /* the paragraph of its help (NULL: the summary) */
    const char *epilogue; /* the help's text after the options, or NULL */
    const char *second;   /* the positional file after MODEL, as a message names it */
    size_t second_off;    /* where in cli_args it goes */
} cli_command;

/* The values of a repeatable option, in the order given. */
#define CLI_LIST_MAX 16
typedef struct cli_list {
    const char *v[CLI_LIST_MAX];
    size_t n;
} cli_list;

/* Every command's options; each command reads its own (the values point
 * into argv). */
typedef struct cli_args {
    const cli_command *cmd;
    const char *model;
    const char *hand; /* verify: HAND */
    const char *data; /* identify: DATA.csv */
    int has_max_nodes;
    size_t max_nodes;
    /* text, latex, c, info, check, verify */
    const char *gravity; /* --gravity X,Y,Z, checked by the library's parser */
    cli_list add;        /* --add FILE */
    int strict;
    const char *frames; /* --frames of text, latex and c */
    int base;           /* --base of text and latex */
    int standalone, steps;
    const char *output, *prefix;
    int kinematics, regressor, use_float, libm_trig, stats, assume_wrapped, target, derivatives;
    size_t max_inline_ops; /* c --max-inline-ops (0: the library's default) */
    /* base, identify */
    int latex; /* also linearize's */
    const char *weights;
    size_t filter;
    /* simulate, linearize */
    double t_end, h, rtol, atol; /* 0: the library's defaults */
    const char *csv, *svg, *method;
    cli_list q0, qd0, tau, param, at, inputs; /* as given: split by cmd_sim.c */
} cli_args;

/* Parses argv (argv[1] the command) into a.  Returns -1 when the command
 * is to run, else the exit code: 0 after --help or --version, EXIT_USAGE
 * after a usage error (printed). */
int cli_parse(int argc, char **argv, cli_args *a);
void cli_print_usage(FILE *f);

/* cmd_sim.c: `simulate` and `linearize`; the exit code. */
int cli_sim_run(const cli_args *a);

#endif
