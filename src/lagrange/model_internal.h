/*
 * src/lagrange/model_internal.h -- the layout of sd_model, shared by the
 * files of src/lagrange only (model.c builds it, derive.c reads it,
 * model_file.c fills it from a file).  Readers in other layers use the
 * public builders and lagrange/model_build.h.
 */
#ifndef SYMDYN_LAGRANGE_MODEL_INTERNAL_H
#define SYMDYN_LAGRANGE_MODEL_INTERNAL_H

#include "expr/workform.h"
#include "lagrange/model_build.h"
#include "symdyn/model.h"

typedef struct sd__coord {
    char *name;
    sd_coord_kind kind;
    sd_expr *q, *qd, *qdd;
    int actuated;
    sd_expr *viscous; /* sum of viscous coefficients, NULL if none */
    sd_expr *coulomb; /* sum of Coulomb coefficients, NULL if none */
} sd__coord;

typedef struct sd__param {
    char *name;
    sd_expr *sym;
    int has_default;
    double def;
} sd__param;

typedef struct sd__const {
    char *name;
    sd_expr *value;
} sd__const;

typedef struct sd__point {
    char *name;
    sd_expr *mass, *pos[3];
} sd__point;

typedef struct sd__frame {
    char *name;
    int parent;
    size_t n;
    sd_xform *x;
} sd__frame;

typedef struct sd__body {
    char *name;
    int frame;
    sd_expr *mass, *com[3], *inertia[9];
    /* NULL, or SD__MOMENTS: the first moment h, the inertia about the
     * frame origin Ibar and the second moment int r r^T dm = tr(Ibar)/2 1 -
     * Ibar (row-major), which stand for mass * com and the inertia.  The
     * regrouped bodies of sd__regroup have them, whose mass is 0 where h
     * is not (no centre of mass); only the recursions over moments
     * (rnea.c, spatial.c) take such bodies. */
    sd_expr **moments;
} sd__body;
#define SD__MOMENTS 21

typedef struct sd__motor {
    size_t coord;
    sd_expr *im, *kr;
} sd__motor;

/* A growable array of exprs or strings: data, count, capacity. */
#define SD__VEC(T) struct { T *v; size_t n, cap; }

/* Where a point, body, kinetic or potential term came from: the statement
 * at line:col of sources[src - 1] (src 0: built through the API). */
typedef struct sd__srcpos {
    size_t src;
    int line, col;
} sd__srcpos;


struct sd_model {
    sd_ctx *ctx;
    char *name;
    SD__VEC(sd__coord) coords;
    SD__VEC(sd__param) params;
    SD__VEC(sd__const) consts;
    SD__VEC(sd__point) points;
    SD__VEC(sd__frame) frames;
    SD__VEC(sd__body) bodies;
    SD__VEC(sd__motor) motors;
    SD__VEC(sd_expr *) kinetic;
    SD__VEC(sd_expr *) potential;
    SD__VEC(sd_expr *) dissipation;
    SD__VEC(char *) warnings;
    SD__VEC(char *) sources;            /* the paths of sd__model_note_source */
    SD__VEC(sd__srcpos) at[SD__ITEM_KINDS]; /* per sd__item_kind, parallel to its items */
    sd_expr *gravity[3];
    int actuated_explicit;
};

/* Grows *v (element size elem, *cap elements) to hold need elements. */
int sd__vec_reserve(sd_ctx *ctx, void **v, size_t *cap, size_t need, size_t elem);
#define SD__VEC_PUSH(ctx, vec, item)                                                    \
    (sd__vec_reserve((ctx), (void **)&(vec).v, &(vec).cap, (vec).n + 1,                 \
                     sizeof(*(vec).v)) == 0                                             \
         ? ((vec).v[(vec).n++] = (item), 0)                                             \
         : -1)

char *sd__strdup(sd_ctx *ctx, const char *s, size_t len);
void sd__strfree(sd_ctx *ctx, char *s);

/* sd__trig_sound, sd__trig_sound_vec: expr/workform.h (trig_form.c) */

#endif
