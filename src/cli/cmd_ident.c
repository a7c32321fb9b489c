/*
 * src/cli/cmd_ident.c -- `symdyn base` and `symdyn identify` (symdyn/ident.h).
 *
 *   symdyn base [--latex] MODEL
 *   symdyn identify [--weights W1,...,Wn] [--filter H] MODEL DATA.csv
 *
 * As the rest of the tool: the whole output is built first and written only
 * when everything succeeded; errors go to stderr as "file:line: error: ..."
 * where there is a line; exit 0 success, 1 bad input, unidentifiable data
 * or failed output, 2 usage error.
 */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "cmd_ident.h"
#include "symdyn/symdyn.h"

static const sd_print_opts latex_format = {SD_FORMAT_LATEX};

/* Removes a standalone document's \end{document} from out (returns 1 if
 * there was one) so that more sections go into its body. */
static int open_document(sd_buf *out, int latex)
{
    static const char end_doc[] = "\\end{document}\n";
    size_t el = sizeof end_doc - 1;
    if (!latex || out->len < el || strcmp(out->data + out->len - el, end_doc) != 0) return 0;
    out->len -= el, out->data[out->len] = 0;
    return 1;
}

static void close_document(sd_buf *out, int was_open)
{
    if (was_open) sd_buf_puts(out, "\\end{document}\n");
}

/* The standard and base parameters of m, as `symdyn base [--latex]`
 * prints them. */
static void put_base(sd_buf *out, const sd_model *m, const sd_base *B, int latex)
{
    const sd_regressor *r = B->reg;
    size_t j, k;
    if (latex) {
        sd_buf_printf(out, "%% %s: %zu standard, %zu base parameters\n", sd_model_name(m), r->nstd,
                      B->nbase);
        sd_buf_puts(out, "\\begin{align*}\n");
        for (j = 0; j < B->nbase; j++) {
            sd_buf_printf(out, "\\beta_{%zu} &= ", j + 1);
            sd_base_emit_beta(B, j, &latex_format, out);
            sd_buf_puts(out, j + 1 < B->nbase ? " \\\\\n" : "\n");
        }
        sd_buf_puts(out, "\\end{align*}\n");
    } else {
        size_t unseen = 0;
        sd_buf_printf(out,
                      "model %s: %zu coordinates, %zu standard parameters, %zu base parameters\n"
                      "(numerical rank of Y stacked over random states: %zu)\n\n",
                      sd_model_name(m), r->n, r->nstd, B->nbase, B->rank);
        sd_buf_puts(out, "standard parameters pi (bodies: about the frame origin, in frame axes):\n");
        for (k = 0; k < r->nstd; k++) {
            sd_buf_printf(out, "  %-16s = ", r->names[k]);
            sd_print_text(r->pi[k], out);
            sd_buf_puts(out, "\n");
        }
        sd_buf_puts(out, "\nbase parameters beta = K pi (tau = Y_b beta + tau0):\n");
        for (j = 0; j < B->nbase; j++) {
            sd_buf_printf(out, "  b%-3zu = ", j + 1);
            sd_base_emit_beta(B, j, NULL, out);
            if (!isnan(B->values[j])) {
                sd_buf_puts(out, "  = ");
                sd_buf_printf(out, "%.10g", B->values[j]);
            }
            if (!B->exact[j]) sd_buf_puts(out, "  (coefficients numeric)");
            sd_buf_puts(out, "\n");
        }
        for (k = 0; k < r->nstd; k++) {
            int seen = 0;
            for (j = 0; j < B->nbase && !seen; j++) seen = !sd_expr_is_zero(B->K[j * r->nstd + k]);
            if (!seen) {
                sd_buf_puts(out, unseen++ ? ", " : "\nnot in the dynamics: ");
                sd_buf_puts(out, r->names[k]);
            }
        }
        if (unseen) sd_buf_puts(out, "\n");
    }
}

int sd__cli_base(const cli_args *a)
{
    const char *model = a->model;
    int latex = a->latex, rc = 0;
    sd_ctx *ctx;
    sd_model *m = NULL;
    sd_regressor *r = NULL;
    sd_base *B = NULL;
    sd_buf out;
    ctx = sd_ctx_new(NULL, NULL);
    if (!ctx) return EXIT_INPUT;
    if (a->has_max_nodes) sd_ctx_set_node_budget(ctx, a->max_nodes);
    sd_buf_init(&out, ctx);
    if (!(m = load_model(ctx, model))) {
        rc = EXIT_INPUT;
        goto done;
    }
    print_model_warnings(m);
    r = sd_model_regressor(m, NULL);
    B = r ? sd_regressor_base(r, NULL) : NULL;
    if (!B) {
        report_ctx_error(ctx, model, "base parameters");
        rc = EXIT_INPUT;
        goto done;
    }
    put_base(&out, m, B, latex);
    if (sd_ctx_status(ctx) != SD_OK) {
        report_ctx_error(ctx, model, "base parameters");
        rc = EXIT_INPUT;
        goto done;
    }
    rc = out.failed ? (error_msg("out of memory"), EXIT_INPUT) : write_stdout(out.data, out.len);
done:
    sd_buf_free(&out);
    sd_base_free(B);
    sd_regressor_free(r);
    sd_model_free(m);
    sd_ctx_free(ctx);
    return rc;
}

/* --weights: one positive number per coordinate, comma separated, into a
 * malloc'ed *w (the caller frees it; NULL, and no weights, without
 * memory).  0, or -1 with the usage error in *rc. */
static int parse_weights(const char *weights, size_t n, double **out, int *rc)
{
    const char *s = weights;
    size_t j;
    double *w = malloc((n ? n : 1) * sizeof *w);
    *out = w;
    for (j = 0; w && j < n; j++) {
        char *end;
        errno = 0;
        w[j] = strtod(s, &end);
        if (end == s || errno || !(w[j] > 0) || !isfinite(w[j]) ||
            (j + 1 < n ? *end != ',' : *end != 0)) {
            usage_error("identify", "--weights needs one positive number per coordinate, "
                                    "comma separated (the model has %zu)", n);
            *rc = EXIT_USAGE;
            return -1;
        }
        s = end + 1;
    }
    return 0;
}

/* The estimate: a summary line, the fit, and the table of base parameters. */
static void print_estimate(sd_buf *out, const sd_model *m, const char *data,
                           const sd_regressor *r, const sd_base *B,
                           const sd_identify_result *res)
{
    size_t j, n = sd_model_ncoords(m);
    sd_buf_printf(out, "identified %s from %s: %zu samples, %zu equations, %zu base parameters\n",
                  sd_model_name(m), data, res->nsamples, res->nsamples * n, res->nbase);
    sd_buf_printf(out, "condition number %.4g, relative residual %.4g\n\n", res->cond,
                  res->rel_residual);
    sd_buf_printf(out, "  %-5s %-16s %16s %12s %9s\n", "beta", "named after", "estimate", "std. dev.",
                  "rel.");
    for (j = 0; j < res->nbase; j++) {
        double rel = res->beta[j] != 0 ? fabs(res->sigma[j] / res->beta[j]) : INFINITY;
        sd_buf_printf(out, "  b%-4zu %-16s %16.9g %12.3g %8.2g%%\n", j + 1, r->names[B->cols[j]],
                      res->beta[j], res->sigma[j], 100 * rel);
    }
}

/* Advice, after the result: a poorly conditioned regressor or a beta whose
 * deviation exceeds its value is excited too weakly. */
static void advise(const char *data, const sd_regressor *r, const sd_base *B,
                   const sd_identify_result *res)
{
    size_t j;
    if (res->cond > 1e4)
        fprintf(stderr, "%s: warning: condition number %.3g: the trajectory excites some "
                        "parameters weakly\n", data, res->cond);
    for (j = 0; j < res->nbase; j++)
        if (!(fabs(res->beta[j]) > res->sigma[j]))
            fprintf(stderr, "%s: warning: b%zu (%s) is not significant: |estimate| <= std. dev.\n",
                    data, j + 1, r->names[B->cols[j]]);
}

int sd__cli_identify(const cli_args *a)
{
    const char *model = a->model, *data = a->data, *weights = a->weights;
    int rc = 0;
    size_t filter = a->filter, j, n;
    sd_ctx *ctx;
    sd_model *m = NULL;
    sd_regressor *r = NULL;
    sd_base *B = NULL;
    sd_table *t = NULL;
    sd_identify_result *res = NULL;
    sd_identify_opts io;
    double *w = NULL;
    sd_buf out;
    ctx = sd_ctx_new(NULL, NULL);
    if (!ctx) return EXIT_INPUT;
    if (a->has_max_nodes) sd_ctx_set_node_budget(ctx, a->max_nodes);
    sd_buf_init(&out, ctx);
    memset(&io, 0, sizeof io);
    if (!(m = load_model(ctx, model))) {
        rc = EXIT_INPUT;
        goto done;
    }
    print_model_warnings(m);
    n = sd_model_ncoords(m);
    if (weights) {
        if (parse_weights(weights, n, &w, &rc) != 0) goto done;
        io.weights = w;
    }
    io.filter = filter;
    t = sd_table_read_file(ctx, data);
    r = t ? sd_model_regressor(m, NULL) : NULL;
    B = r ? sd_regressor_base(r, NULL) : NULL;
    res = B ? sd_identify(B, NULL, t, data, &io) : NULL;
    if (!res) {
        report_ctx_error(ctx, data, "identification");
        rc = EXIT_INPUT;
        goto done;
    }
    if (res->rank < res->nbase) {
        fprintf(stderr,
                "%s: error: the data do not excite every base parameter (rank %zu of %zu); "
                "not identifiable:", data, res->rank, res->nbase);
        for (j = 0; j < res->nbase; j++)
            if (!res->identifiable[j]) fprintf(stderr, " b%zu (%s)", j + 1, r->names[B->cols[j]]);
        fprintf(stderr, "\nno estimate printed: use a trajectory that moves every joint "
                        "(see docs/identification.md)\n");
        rc = EXIT_INPUT;
        goto done;
    }
    print_estimate(&out, m, data, r, B, res);
    if (sd_ctx_status(ctx) != SD_OK) {
        report_ctx_error(ctx, data, "identification");
        rc = EXIT_INPUT;
        goto done;
    }
    rc = out.failed ? (error_msg("out of memory"), EXIT_INPUT) : write_stdout(out.data, out.len);
    if (rc == 0) advise(data, r, B, res);
done:
    sd_buf_free(&out);
    sd_identify_result_free(res);
    sd_table_free(t);
    sd_base_free(B);
    sd_regressor_free(r);
    sd_model_free(m);
    sd_ctx_free(ctx);
    free(w);
    return rc;
}

sd_status sd__cli_frames(sd_model *m, const char *names, int latex, sd_buf *out)
{
    sd_kinematics *k = sd_model_kinematics(m, NULL);
    sd_status s;
    int was_open;
    if (!k) return sd_ctx_status(sd_model_ctx(m));
    was_open = open_document(out, latex);
    sd_buf_puts(out, "\n");
    s = sd_kinematics_emit(k, names, latex ? &latex_format : NULL, out);
    close_document(out, was_open);
    sd_kinematics_free(k);
    return s;
}

sd_status sd__cli_base_emit(sd_model *m, int latex, sd_buf *out)
{
    sd_regressor *r = sd_model_regressor(m, NULL);
    sd_base *B = r ? sd_regressor_base(r, NULL) : NULL;
    int was_open;
    if (B) {
        was_open = open_document(out, latex);
        sd_buf_puts(out, "\n");
        put_base(out, m, B, latex);
        close_document(out, was_open);
    }
    sd_base_free(B);
    sd_regressor_free(r);
    return sd_ctx_status(sd_model_ctx(m));
}

void sd__cli_info_frames(const sd_model *m, sd_buf *b)
{
    size_t i, nf = sd_model_nframes(m);
    sd_buf_printf(b, "frames (%zu):\n", nf);
    for (i = 0; i < nf; i++) sd_buf_printf(b, "  %s\n", sd_model_frame_name(m, i));
}
