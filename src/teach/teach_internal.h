/* teach_internal.h -- shared by the hand-derivation reader (hand*.c) and
 * the comparison (verify.c). */
#ifndef SYMDYN_TEACH_INTERNAL_H
#define SYMDYN_TEACH_INTERNAL_H

#include "symdyn/symdyn.h"

/* What a hand entry claims to be. */
typedef enum hand_kind {
    HK_TAU = 0, /* the equation of motion of coordinate i: value = generalized force */
    HK_M,       /* M[i][j] */
    HK_C,       /* C[i][j] */
    HK_G,       /* G[i] */
    HK_D,       /* D[i] */
    HK_V,       /* (C qd)[i] */
    HK_T,       /* kinetic energy */
    HK_U,       /* potential energy */
    HK_L        /* Lagrangian */
} hand_kind;

typedef struct hand_item {
    hand_kind kind;
    size_t i, j;      /* 0-based */
    sd_expr *value;   /* what the person wrote for it */
    int homogeneous;  /* an equation `... = 0`: the value may be off by the sign */
    int latex;        /* written in LaTeX (diagnoses print in LaTeX) */
    size_t off;       /* byte offset of the item in the text, for ordering */
    int line, col;    /* its position, for the report */
} hand_item;

typedef struct hand_list {
    hand_item *v;
    size_t n, cap;
} hand_list;

/* Grows the array *v of *cap elements of size elem to hold need: 0, or -1
 * (SD_ENOMEM in the context).  One place for the three growing arrays of
 * the reader and the comparison. */
int sd__teach_grow(sd_ctx *ctx, void **v, size_t *cap, size_t need, size_t elem);

/* Reads every entry of text[0..len) into *out (items allocated from the
 * context; free with hand_list_free).  Returns SD_OK or the status, with
 * "path:line:col: error: ..." in the context. */
sd_status sd__hand_read(sd_ctx *ctx, const sd_model *m, const char *path, const char *text,
                        size_t len, hand_list *out);
void sd__hand_list_free(sd_ctx *ctx, hand_list *l);

#endif
