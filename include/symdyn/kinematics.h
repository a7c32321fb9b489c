/*
 * symdyn/kinematics.h -- frame poses and Jacobians (src/kinematics).
 *
 * Conventions (as in the rest of the API): a zeroed option struct (or NULL)
 * means the defaults; outputs are the last arguments; functions return an
 * sd_status or NULL and leave the message in the model's context; results
 * are owned by the returned struct, freed with sd_kinematics_free (NULL
 * allowed), and refer to the model, which must outlive them; expressions
 * belong to the context.
 *
 * For every frame f of the model (model-file frames, DH links, URDF links
 * including merged fixed ones, in model order):
 *   T    world <- f homogeneous transform, row-major 4x4: T[0..3) the first
 *        row of R and p_x, ..., T[12..16) = 0 0 0 1; R's columns are f's
 *        axes in world coordinates, p its origin;
 *   J    the geometric Jacobian of f's origin, 6 x n row-major: rows 0-2 the
 *        linear velocity of the origin, rows 3-5 the angular velocity of f,
 *        both in world coordinates: (v, w) = J qd;
 *   Jdqd dJ/dt qd (6), so that the origin's acceleration and f's angular
 *        acceleration are J qdd + Jdqd.
 * Entries are brought to the trigonometric normal form where that stays
 * small (as M is).
 */
#ifndef SYMDYN_KINEMATICS_H
#define SYMDYN_KINEMATICS_H

#include "symdyn/model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Frames of a model: count, name (owned by the model), index by name (-1),
 * parent frame index (-1: the world, or i out of range). */
SD_API size_t sd_model_nframes(const sd_model *m);
SD_API const char *sd_model_frame_name(const sd_model *m, size_t i);
SD_API int sd_model_frame_parent(const sd_model *m, size_t i);

typedef struct sd_kinematics_opts {
    int no_simplify; /* 1: keep the entries as DAGs */
} sd_kinematics_opts;

typedef struct sd_frame_kin {
    const char *name;
    sd_expr *T[16];
    sd_expr **J;     /* 6 x n */
    sd_expr *Jdqd[6];
} sd_frame_kin;

typedef struct sd_kinematics {
    sd_ctx *ctx;
    const sd_model *model;
    size_t n, nframes;
    sd_frame_kin *frames; /* nframes */
} sd_kinematics;

SD_API sd_kinematics *sd_model_kinematics(const sd_model *m, const sd_kinematics_opts *opts);
SD_API void sd_kinematics_free(sd_kinematics *k);

/* T, J and Jdqd of the frames named in the comma-separated list `names`
 * (NULL: every frame) as text or LaTeX (opts->format; NULL: text), appended
 * to buf.  An unknown name is SD_EINVAL. */
SD_API sd_status sd_kinematics_emit(const sd_kinematics *k, const char *names,
                                    const sd_print_opts *opts, sd_buf *buf);

#ifdef __cplusplus
}
#endif

#endif /* SYMDYN_KINEMATICS_H */
