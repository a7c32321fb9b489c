/*
 * src/kinematics/kinematics.c -- sd_model_kinematics: poses from the frame
 * composition that derive() uses (lagrange/frame_pose.h), the linear
 * Jacobian as dp/dq, the angular one as R times the body-frame angular
 * Jacobian, and dJ/dt qd by the total time derivative.
 */
#include "symdyn/kinematics.h"
#include "expr/print_opts.h"
#include "ident/ident_internal.h" /* sd__ident_vec: the array helpers */
#include "lagrange/frame_pose.h"
#include "lagrange/model_internal.h"

#include <string.h>

/* Per-entry term bound of the normal form, as derive()'s ENTRY_BOUND. */
#define KIN_BOUND 500

size_t sd_model_nframes(const sd_model *m) { return sd__model_nframes(m); }

const char *sd_model_frame_name(const sd_model *m, size_t i)
{
    return m && i < m->frames.n ? m->frames.v[i].name : NULL;
}

int sd_model_frame_parent(const sd_model *m, size_t i)
{
    return m && i < m->frames.n ? m->frames.v[i].parent : -1;
}

static sd_expr *simp(sd_ctx *ctx, sd_expr *e, int on)
{
    sd_expr *r;
    if (!on || !e) return e;
    r = sd_expr_normal_bounded(ctx, e, KIN_BOUND);
    if (!r || r == e) return r;
    return sd_expr_dag_size(ctx, r) <= sd_expr_dag_size(ctx, e) ? r : e;
}

#define vec sd__ident_vec
#define vec_free sd__ident_vec_free

void sd_kinematics_free(sd_kinematics *k)
{
    size_t f;
    if (!k) return;
    if (k->frames) {
        for (f = 0; f < k->nframes; f++)
            vec_free(k->ctx, k->frames[f].J, 6 * k->n);
        sd_ctx_dealloc(k->ctx, k->frames, (k->nframes ? k->nframes : 1) * sizeof *k->frames);
    }
    sd_ctx_dealloc(k->ctx, k, sizeof *k);
}

sd_kinematics *sd_model_kinematics(const sd_model *m, const sd_kinematics_opts *opts)
{
    sd_ctx *ctx;
    sd_kinematics *k;
    size_t n, nf, f, j;
    sd_expr **R = NULL, **P = NULL, **Jw = NULL;
    int on = !(opts && opts->no_simplify);
    if (!m) return NULL;
    ctx = m->ctx;
    if (sd_ctx_status(ctx) != SD_OK) return NULL;
    n = m->coords.n, nf = m->frames.n;
    k = sd_ctx_alloc(ctx, sizeof *k);
    if (!k) return NULL;
    memset(k, 0, sizeof *k);
    k->ctx = ctx, k->model = m, k->n = n, k->nframes = nf;
    k->frames = sd_ctx_alloc(ctx, (nf ? nf : 1) * sizeof *k->frames);
    R = vec(ctx, 9 * nf), P = vec(ctx, 3 * nf), Jw = vec(ctx, 3 * n * nf);
    if (!k->frames || !R || !P || !Jw) goto fail;
    memset(k->frames, 0, (nf ? nf : 1) * sizeof *k->frames);
    if (sd__model_frame_poses(m, R, P, Jw) != SD_OK) goto fail;
    for (f = 0; f < nf; f++) {
        sd_frame_kin *fk = &k->frames[f];
        sd_expr *const *Rf = R + 9 * f, *const *pf = P + 3 * f, *const *wf = Jw + 3 * n * f;
        int r, c;
        fk->name = m->frames.v[f].name;
        fk->J = vec(ctx, 6 * n);
        if (!fk->J) goto fail;
        for (r = 0; r < 3; r++) {
            for (c = 0; c < 3; c++) fk->T[r * 4 + c] = simp(ctx, Rf[r * 3 + c], on);
            fk->T[r * 4 + 3] = simp(ctx, pf[r], on);
            fk->T[12 + r] = sd_expr_int(ctx, 0);
        }
        fk->T[15] = sd_expr_int(ctx, 1);
        for (j = 0; j < n; j++)
            for (r = 0; r < 3; r++) {
                sd_expr *t[3];
                fk->J[r * n + j] = simp(ctx, sd_expr_diff(ctx, pf[r], m->coords.v[j].q), on);
                for (c = 0; c < 3; c++) t[c] = sd_expr_mul(ctx, Rf[r * 3 + c], wf[3 * j + c]);
                fk->J[(3 + r) * n + j] = simp(ctx, sd_expr_add_n(ctx, 3, t), on);
            }
        for (r = 0; r < 6; r++) {
            sd_expr *s = sd_expr_int(ctx, 0);
            for (j = 0; j < n; j++)
                s = sd_expr_add(ctx, s, sd_expr_mul(ctx, sd_expr_dt(ctx, fk->J[r * n + j]), m->coords.v[j].qd));
            fk->Jdqd[r] = simp(ctx, s, on);
        }
        if (sd_ctx_status(ctx) != SD_OK) goto fail;
    }
    vec_free(ctx, R, 9 * nf), vec_free(ctx, P, 3 * nf), vec_free(ctx, Jw, 3 * n * nf);
    return k;
fail:
    if (sd_ctx_status(ctx) == SD_OK) sd_ctx_error(ctx, SD_ENOMEM, "out of memory");
    vec_free(ctx, R, 9 * nf), vec_free(ctx, P, 3 * nf), vec_free(ctx, Jw, 3 * n * nf);
    if (!k->frames) k->nframes = 0;
    sd_kinematics_free(k);
    return NULL;
}

static void put_expr(sd_buf *b, sd_expr *e, int latex)
{
    if (latex) sd_print_latex(e, b);
    else sd_print_text(e, b);
}

static sd_status emit_frame(const sd_kinematics *k, const sd_frame_kin *fk, int latex, sd_buf *b)
{
    size_t n = k->n, r, c;
    if (latex) {
        sd_buf_printf(b, "%% frame %s\n\\begin{align*}\nT_{\\mathrm{%s}} &= \\begin{bmatrix}\n", fk->name, fk->name);
        for (r = 0; r < 4; r++) {
            for (c = 0; c < 4; c++) {
                put_expr(b, fk->T[r * 4 + c], 1);
                sd_buf_puts(b, c < 3 ? " & " : r < 3 ? " \\\\\n" : "\n");
            }
        }
        sd_buf_printf(b, "\\end{bmatrix} \\\\\nJ_{\\mathrm{%s}} &= \\begin{bmatrix}\n", fk->name);
        for (r = 0; r < 6; r++)
            for (c = 0; c < n; c++) {
                put_expr(b, fk->J[r * n + c], 1);
                sd_buf_puts(b, c + 1 < n ? " & " : r < 5 ? " \\\\\n" : "\n");
            }
        sd_buf_printf(b, "\\end{bmatrix} \\\\\n\\dot{J}_{\\mathrm{%s}} \\dot{q} &= \\begin{bmatrix}\n", fk->name);
        for (r = 0; r < 6; r++) {
            put_expr(b, fk->Jdqd[r], 1);
            sd_buf_puts(b, r < 5 ? " \\\\\n" : "\n");
        }
        sd_buf_puts(b, "\\end{bmatrix}\n\\end{align*}\n");
    } else {
        sd_buf_printf(b, "frame %s: pose T = world <- %s (row-major 4x4)\n", fk->name, fk->name);
        for (r = 0; r < 3; r++)
            for (c = 0; c < 4; c++) {
                sd_buf_printf(b, "  T[%zu,%zu] = ", r + 1, c + 1);
                put_expr(b, fk->T[r * 4 + c], 0);
                sd_buf_puts(b, "\n");
            }
        sd_buf_printf(b, "frame %s: Jacobian J (rows 1-3 linear, 4-6 angular, world axes)\n", fk->name);
        for (r = 0; r < 6; r++)
            for (c = 0; c < n; c++) {
                sd_buf_printf(b, "  J[%zu,%zu] = ", r + 1, c + 1);
                put_expr(b, fk->J[r * n + c], 0);
                sd_buf_puts(b, "\n");
            }
        sd_buf_printf(b, "frame %s: Jdot qd\n", fk->name);
        for (r = 0; r < 6; r++) {
            sd_buf_printf(b, "  Jdqd[%zu] = ", r + 1);
            put_expr(b, fk->Jdqd[r], 0);
            sd_buf_puts(b, "\n");
        }
    }
    return sd_ctx_status(k->ctx);
}

sd_status sd_kinematics_emit(const sd_kinematics *k, const char *names, const sd_print_opts *opts,
                             sd_buf *buf)
{
    size_t f;
    int latex;
    if (!k || !buf) return SD_EINVAL;
    if ((latex = sd__print_latex(k->ctx, opts, "sd_kinematics_emit")) < 0) return SD_EINVAL;
    if (!names) {
        for (f = 0; f < k->nframes; f++)
            if (emit_frame(k, &k->frames[f], latex, buf) != SD_OK) break;
        return sd_ctx_status(k->ctx);
    }
    while (*names) {
        const char *e = strchr(names, ',');
        size_t len = e ? (size_t)(e - names) : strlen(names);
        int found = 0;
        for (f = 0; f < k->nframes && !found; f++)
            if (strlen(k->frames[f].name) == len && strncmp(k->frames[f].name, names, len) == 0) {
                found = 1;
                if (emit_frame(k, &k->frames[f], latex, buf) != SD_OK) return sd_ctx_status(k->ctx);
            }
        if (!found)
            return sd_ctx_error(k->ctx, SD_EINVAL, "no frame '%.*s' (see `symdyn info`)", (int)(len > 200 ? 200 : len), names);
        names += len + (e != NULL);
    }
    return sd_ctx_status(k->ctx);
}
