/*
 * symdyn/model.h -- mechanical models and their Euler-Lagrange derivation.
 *
 * A model lives in a context (symdyn/expr.h) and is built by calls below or
 * read from a model file (sd_model_read_file) or a URDF file
 * (sd_model_read_urdf).  sd_model_derive() turns it into
 *
 *     M(q) qdd + C(q, qd) qd + G(q) + D(q, qd) = tau
 *
 * Conventions: those of symdyn/expr.h (one error channel, the context's
 * status; NULL or zeroed options are the defaults; outputs last; NULL and
 * lifetime rules).  Here in particular:
 *  - a model belongs to its context and must not outlive it; every
 *    expression it hands out belongs to the context;
 *  - an sd_dynamics points to its model (d->model) and reads it (names,
 *    parameters, warnings) until sd_dynamics_free: free the dynamics first,
 *    then the model, then the context;
 *  - strings returned (names, warnings) live as long as the model.
 *
 * Naming: coordinate `q` gets the velocity symbol `q_dot` and the
 * acceleration symbol `q_ddot`, declared as time derivatives in the context.
 */
#ifndef SYMDYN_MODEL_H
#define SYMDYN_MODEL_H

#include "symdyn/expr.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct sd_model sd_model;

typedef enum sd_coord_kind {
    SD_REVOLUTE = 0, /* an angle (radians) */
    SD_PRISMATIC     /* a length or any other non-angular coordinate */
} sd_coord_kind;

/* An elementary transform of a frame chain. */
typedef enum sd_xform_kind {
    SD_ROT_X = 0, SD_ROT_Y, SD_ROT_Z, /* rotation by `amount` (radians) */
    SD_TRANS_X, SD_TRANS_Y, SD_TRANS_Z, /* translation by `amount` */
    SD_ROT_AXIS /* rotation by `amount` about the unit vector `axis` */
} sd_xform_kind;

typedef struct sd_xform {
    sd_xform_kind kind;
    sd_expr *amount;
    sd_expr *axis[3]; /* SD_ROT_AXIS only */
} sd_xform;

/* A new empty model named `name` in ctx (the name is copied).  NULL on out
 * of memory. */
SD_API sd_model *sd_model_new(sd_ctx *ctx, const char *name);
/* Frees the model (its expressions belong to the context).  NULL allowed. */
SD_API void sd_model_free(sd_model *m);
/* The context the model was made in (NULL for NULL): lets a function that
 * is handed only a model report errors and build expressions. */
SD_API sd_ctx *sd_model_ctx(const sd_model *m);
SD_API const char *sd_model_name(const sd_model *m);

/* Adds a generalized coordinate; returns its index (0-based) or -1 on error
 * (duplicate name, invalid name). */
SD_API int sd_model_add_coord(sd_model *m, const char *name, sd_coord_kind kind);
SD_API size_t sd_model_ncoords(const sd_model *m);
SD_API sd_expr *sd_model_q(const sd_model *m, size_t i);   /* the coordinate */
SD_API sd_expr *sd_model_qd(const sd_model *m, size_t i);  /* its velocity */
SD_API sd_expr *sd_model_qdd(const sd_model *m, size_t i); /* its acceleration */
SD_API sd_coord_kind sd_model_coord_kind(const sd_model *m, size_t i);

/* A symbolic parameter (mass, length, ...), optionally with a default value
 * used by generated code and benchmarks.  Returns the symbol or NULL. */
SD_API sd_expr *sd_model_add_param(sd_model *m, const char *name, int has_default,
                                   double default_value);
SD_API size_t sd_model_nparams(const sd_model *m);
SD_API sd_expr *sd_model_param(const sd_model *m, size_t i);
/* 1 and *value if parameter i has a default, else 0. */
SD_API int sd_model_param_default(const sd_model *m, size_t i, double *value);

/* A named constant: every later use of `name` in model files stands for
 * `value`.  (Through the C API, simply use the expression.) */
SD_API sd_status sd_model_add_constant(sd_model *m, const char *name, sd_expr *value);
/* The expression a name stands for in this model: coordinate, velocity
 * (name_dot), acceleration, parameter or constant; NULL if none. */
SD_API sd_expr *sd_model_lookup(const sd_model *m, const char *name, size_t len);

/* Gravity acceleration vector in world coordinates, e.g. (0, -g, 0).
 * The default is zero gravity. */
SD_API sd_status sd_model_set_gravity(sd_model *m, sd_expr *const g[3]);

/* A point mass at world position pos (expressions of the coordinates only:
 * a velocity or acceleration in pos is SD_EINVAL). */
SD_API sd_status sd_model_add_point_mass(sd_model *m, const char *name, sd_expr *mass,
                                         sd_expr *const pos[3]);

/* A frame: the transform of `parent` (-1 for the world frame) followed by the
 * chain xforms[0], xforms[1], ... (each in the frame produced by the ones
 * before it).  Returns the frame index or -1. */
SD_API int sd_model_add_frame(sd_model *m, const char *name, int parent, size_t n,
                              const sd_xform *xforms);
SD_API int sd_model_find_frame(const sd_model *m, const char *name);

/* A Denavit-Hartenberg frame for joint coordinate `coord` after frame
 * `parent` (-1: world).  Standard: Rz(theta) Tz(d) Tx(a) Rx(alpha);
 * modified (Craig): Rx(alpha) Tx(a) Rz(theta) Tz(d).  For a revolute
 * coordinate theta = q + offset (d constant); for a prismatic one
 * d = q + offset (theta constant): pass the constant one in theta/d and the
 * joint offset in offset.  Returns the frame index or -1. */
typedef enum sd_dh_convention { SD_DH_STANDARD = 0, SD_DH_MODIFIED } sd_dh_convention;
SD_API int sd_model_add_dh_frame(sd_model *m, const char *name, int parent,
                                 sd_dh_convention conv, size_t coord, sd_expr *a,
                                 sd_expr *alpha, sd_expr *d, sd_expr *theta,
                                 sd_expr *offset);

/* A rigid body attached to `frame`: mass, centre of mass `com` in frame
 * coordinates and the inertia tensor about the centre of mass in frame axes,
 * row-major 3x3 (must be symmetric).  Kinetic energy
 * T = 1/2 m v_c.v_c + 1/2 w.I w, w the frame's angular velocity. */
SD_API sd_status sd_model_add_body(sd_model *m, const char *name, int frame, sd_expr *mass,
                                   sd_expr *const com[3], sd_expr *const inertia[9]);

/* Extra energy terms: kinetic (may use velocities, e.g. 1/2*I_m*(k_r*q_dot)^2)
 * and potential (coordinates only, e.g. 1/2*k*(q1 - q2)^2). */
SD_API sd_status sd_model_add_kinetic(sd_model *m, sd_expr *t);
SD_API sd_status sd_model_add_potential(sd_model *m, sd_expr *u);

/* Viscous friction b*q_dot on coordinate i; Coulomb friction fc*sign(q_dot);
 * a general Rayleigh dissipation function R(q, qd) with D = dR/dqd. */
SD_API sd_status sd_model_add_viscous(sd_model *m, size_t i, sd_expr *b);
SD_API sd_status sd_model_add_coulomb(sd_model *m, size_t i, sd_expr *fc);
SD_API sd_status sd_model_add_dissipation(sd_model *m, sd_expr *rayleigh);

/* A motor with rotor inertia Im driving coordinate i through gear ratio kr:
 * adds 1/2 Im kr^2 qd_i^2 to T. */
SD_API sd_status sd_model_add_motor(sd_model *m, size_t i, sd_expr *rotor_inertia,
                                    sd_expr *gear_ratio);

/* Which coordinates carry an input torque/force.  By default all do; the
 * first call with actuated != 0 makes only the named ones actuated. */
SD_API sd_status sd_model_set_actuated(sd_model *m, size_t i, int actuated);
SD_API int sd_model_is_actuated(const sd_model *m, size_t i);

/* ------------------------------------------------------------------------ */
/* Reading models                                                            */

/* Reads a model file (format: docs/model-format.md).  `path` is used in
 * messages ("path:line:col: error: ...") and for the default model name.
 * text/len: the file contents; text NULL: read the file `path` ("-" or
 * NULL: standard input).
 * On error returns NULL; the message in the context starts with
 * "path:line:col: error: ". */
SD_API sd_model *sd_model_read(sd_ctx *ctx, const char *path, const char *text, size_t len);

/* Reads the statements of a model file into the existing model m (after
 * its own coordinates, frames and parameters, which the statements may
 * name): how a payload, a motor or friction is added to a URDF robot.  A
 * `model` statement is an error; an empty file adds nothing.  Same
 * path/text conventions and messages as sd_model_read.  On error the model
 * keeps what the statements before the failing one added: free it. */
SD_API sd_status sd_model_read_into(sd_model *m, const char *path, const char *text, size_t len);

/* Reads a URDF robot description (src/import/urdf.c); same conventions. */
SD_API sd_model *sd_model_read_urdf(sd_ctx *ctx, const char *path, const char *text, size_t len);

/* By file name and contents: ".urdf", or any file whose first character
 * (after a UTF-8 byte order mark and white space) is '<' -- e.g. a URDF
 * named ".xml" -- is URDF, anything else the model format.  "-" is
 * standard input (at most 64 MiB), chosen by its first character too. */
SD_API sd_model *sd_model_load(sd_ctx *ctx, const char *path);

/* ------------------------------------------------------------------------ */
/* The derivation                                                            */

/* sd_derive_opts.simplify: the trigonometric normal form of M, C, G, D where
 * it pays.  0 is the default, which is on, like a NULL opts. */
#define SD_SIMPLIFY_DEFAULT 0
#define SD_SIMPLIFY_ON 1
#define SD_SIMPLIFY_OFF (-1)

typedef struct sd_derive_opts {
    /* SD_SIMPLIFY_DEFAULT (0, on), SD_SIMPLIFY_ON (1) or SD_SIMPLIFY_OFF
     * (-1).  Note: a zeroed struct used to mean "off" while a NULL opts
     * meant "on"; {1, ...} still means on, and a caller that wrote 0 to turn
     * simplification off writes SD_SIMPLIFY_OFF now. */
    int simplify;
    int compact;   /* 1: also fill the *_compact fields for printing; 0 (default): not */
} sd_derive_opts;

/* The derived dynamics.  All arrays have n (vectors) or n*n (row-major
 * matrices) entries.  Owned by the struct; free with sd_dynamics_free. */
typedef struct sd_dynamics {
    sd_ctx *ctx;
    const sd_model *model;
    size_t n;
    sd_expr **q, **qd, **qdd; /* the symbols */
    sd_expr *T, *U, *L;       /* energies and Lagrangian */
    sd_expr *R;               /* Rayleigh dissipation function (0 if none) */
    sd_expr **M;              /* mass matrix, symmetric */
    sd_expr **C;              /* Coriolis matrix from Christoffel symbols */
    sd_expr **G;              /* gravity vector dU/dq */
    sd_expr **D;              /* dissipation dR/dqd */
    sd_expr **V;              /* C qd, the Coriolis/centripetal vector */
    sd_expr **tau;            /* M qdd + C qd + G + D, equation of motion i */
    /* compact forms for printing (NULL unless opts->compact) */
    sd_expr *T_compact, *U_compact, *L_compact;
    sd_expr **M_compact, **C_compact, **G_compact, **D_compact, **tau_compact;
} sd_dynamics;

/* Derives the model's dynamics.  NULL on error. */
SD_API sd_dynamics *sd_model_derive(sd_model *m, const sd_derive_opts *opts);
SD_API void sd_dynamics_free(sd_dynamics *d);

/* The Euler-Lagrange residual of coordinate i computed directly,
 * d/dt dL/dqd_i - dL/dq_i + D_i, with no use of M, C or G: the self-check
 * that must equal tau[i]. */
SD_API sd_expr *sd_dynamics_el_residual(const sd_dynamics *d, size_t i);

/* The self-check of `symdyn check` (method: src/lagrange/check.c):
 *   - tau_i equals sd_dynamics_el_residual(d, i) for every i: exactly where
 *     the model's numbers are exact; where it holds floating-point numbers,
 *     every coefficient of the difference within relative 1e-9 of the
 *     largest coefficient of tau_i; numerically at 8 sampled states (same
 *     tolerance) once the symbolic comparison has spent its work budget, so
 *     the check ends in bounded time;
 *   - M is symmetric (the same comparison);
 *   - M is positive definite: no diagonal entry identically 0, and a
 *     Cholesky factorisation with relative pivot tolerance 1e-9 succeeds at
 *     8 sampled configurations (parameters at their defaults, others in
 *     [0.5, 1.5]).
 * d is not modified (its context gets new expressions).  On SD_OK
 * *passed is 1 and one line "OK: ..." is appended to report, or *passed
 * is 0 and one line "check failed: MODEL: WHAT" per finding (the first
 * failing one) is appended.  Another status (out of memory, node budget,
 * d NULL: SD_EINVAL) means the check could not be made: *passed is 0 and
 * the message is in the context (except for d NULL).  passed and report
 * must not be NULL (SD_EINVAL). */
SD_API sd_status sd_dynamics_check(const sd_dynamics *d, int *passed, sd_buf *report);

/* ------------------------------------------------------------------------ */
/* Warnings (appended by the lagrange module)                               */

/* Problems that do not stop a derivation but deserve a look, recorded while
 * the model is built: a numeric inertia tensor that violates the triangle
 * inequality (the PUMA 560 data does), a body with zero mass but a nonzero
 * inertia.  Messages are owned by the model; the model reader prefixes
 * them with "path:line:col: warning: ".  i >= nwarnings gives NULL. */
SD_API size_t sd_model_nwarnings(const sd_model *m);
SD_API const char *sd_model_warning(const sd_model *m, size_t i);

#ifdef __cplusplus
}
#endif

#endif /* SYMDYN_MODEL_H */
