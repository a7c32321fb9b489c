/*
 * symdyn/sim.h -- forward simulation (src/sim) and linearization
 * (src/control) of derived dynamics.
 *
 * Conventions, as in the rest of the API:
 *  - option structs: a zeroed struct (or a NULL pointer) means the defaults
 *    documented on each field;
 *  - outputs come last in every argument list;
 *  - one error channel: functions return an sd_status (or NULL) and leave the
 *    message in the context of the dynamics (sd_ctx_errmsg); nothing is
 *    printed;
 *  - a NULL required argument is SD_EINVAL (or a NULL result);
 *  - every object here borrows the sd_dynamics (and through it the model and
 *    the context) it was made from: free it before them.
 *
 * Values given by name (parameters, initial state, torques, the
 * linearization point) are sd_named_value pairs whose value is expression
 * text read by sd_parse: "pi/2", "0.5", "-k*q" are all fine where the field
 * says which names may occur.
 */
#ifndef SYMDYN_SIM_H
#define SYMDYN_SIM_H

#include "symdyn/model.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct sd_named_value {
    const char *name;  /* a parameter, coordinate or velocity name */
    const char *value; /* expression text (sd_parse syntax) */
} sd_named_value;

/* ------------------------------------------------------------------------ */
/* The simulated system                                                      */

typedef struct sd_system_opts {
    /* Parameter values (constant expressions).  A parameter not listed takes
     * the model's default; one with neither is SD_EINVAL naming it. */
    size_t nparams;
    const sd_named_value *params;
    /* Input torque/force of coordinate `name` as an expression of t, the
     * coordinates, the velocities (name_dot) and the parameters.  Coordinates
     * not listed get 0.  A name that is not a coordinate, or an unknown
     * symbol in the expression, is SD_EINVAL with the list of valid names. */
    size_t ntau;
    const sd_named_value *tau;
} sd_system_opts;

/* The model's forward dynamics with numeric parameters, compiled once into a
 * straight-line evaluator of M, C qd, G, D, T, U and tau (no compiler at run
 * time).  Returns NULL on error (message in d->ctx).  opts may be NULL. */
typedef struct sd_system sd_system;
SD_API sd_system *sd_system_new(const sd_dynamics *d, const sd_system_opts *opts);
SD_API void sd_system_free(sd_system *s); /* NULL allowed */
SD_API size_t sd_system_n(const sd_system *s);

/* *out = the numeric value of parameter i of the model in this system (i <
 * sd_model_nparams).  i out of range is SD_EINVAL with the message in the
 * context, and *out is left alone; NULL s or out is SD_EINVAL.  (It used to
 * return the value, NaN for a bad i: a call with two arguments no longer
 * compiles.) */
SD_API sd_status sd_system_param(const sd_system *s, size_t i, double *out);

/* qdd = M^-1 (tau(t, q, qd) - C qd - G - D) by a Cholesky factorisation.
 * Each array has n entries.  M not positive definite is SD_EDOMAIN, a
 * non-finite value SD_EOVERFLOW; the message gives t and the state.  The
 * optional outputs tau_out, T, U may be NULL. */
SD_API sd_status sd_system_forward(sd_system *s, double t, const double *q, const double *qd,
                                   double *qdd, double *tau_out, double *T, double *U);

/* ------------------------------------------------------------------------ */
/* Integration                                                               */

typedef enum sd_sim_method {
    SD_SIM_RK4 = 0, /* classical Runge-Kutta, fixed step h */
    SD_SIM_DOPRI5   /* Dormand-Prince 5(4), adaptive, local extrapolation */
} sd_sim_method;

/* Called now and then with the current time; a nonzero return stops the
 * run with SD_EINVAL ("interrupted"). */
typedef int (*sd_sim_progress_fn)(void *ud, double t, double t_end);

typedef struct sd_sim_opts {
    double t_end;         /* end time; 0: 5 s */
    double h;             /* RK4: the step; DOPRI5: the output interval (its
                           * own steps never cross an output time); 0: 1e-3 */
    sd_sim_method method; /* 0: RK4 */
    double rtol, atol;    /* DOPRI5 tolerances; 0: 1e-8 and 1e-10 */
    sd_sim_progress_fn progress; /* may be NULL */
    void *progress_ud;
} sd_sim_opts;

/* A computed motion: npoints rows at times t[k] (t[0] = 0, the last at
 * t_end), each with the state x[k*2n .. k*2n+2n) = (q, qd), the kinetic
 * energy T, the potential energy U, E = T + U, the work W_tau of the input
 * (integral of tau . qd) and the work W_fric of the dissipation (integral
 * of -D . qd, <= 0), so that E(t) - E(0) = W_tau + W_fric up to the
 * integration error.  Owned by the struct; sd_trajectory_free releases it. */
typedef struct sd_trajectory {
    sd_ctx *ctx;
    const sd_model *model; /* borrowed: names and coordinate kinds */
    size_t n, npoints;
    double *t, *x, *T, *U, *E, *W_tau, *W_fric;
    size_t nsteps, nrejected; /* integrator steps taken and rejected */
} sd_trajectory;

/* Integrates from (q0, qd0) (n entries each; NULL: zeros) with opts (NULL:
 * the defaults).  On any failure (M not positive definite, non-finite
 * value, DOPRI5 step below 1e-12 of the time scale, more than 10^8 steps,
 * interrupted) returns the status with a message giving the time and
 * state, *out NULL: no partial motion, never a NaN row. */
SD_API sd_status sd_system_simulate(sd_system *s, const double *q0, const double *qd0,
                                    const sd_sim_opts *opts, sd_trajectory **out);
/* The old name and order (the options before the initial state), kept so
 * that its callers run unchanged: sd_system_simulate(s, q0, qd0, opts, out). */
SD_API sd_status sd_simulate(sd_system *s, const sd_sim_opts *opts, const double *q0,
                             const double *qd0, sd_trajectory **out)
    SD_DEPRECATED("use sd_system_simulate(s, q0, qd0, opts, out)");
SD_API void sd_trajectory_free(sd_trajectory *tr); /* NULL allowed */

/* Initial coordinates and velocities from sd_named_value pairs (names of
 * coordinates for q, of coordinates or velocities (name_dot) for qd; the
 * values are constant expressions, parameters allowed).  Unlisted entries
 * are 0.  q0/qd0: n entries each, written only on SD_OK. */
SD_API sd_status sd_system_initial_state(const sd_system *s, size_t nq, const sd_named_value *q,
                                         size_t nqd, const sd_named_value *qd, double *q0,
                                         double *qd0);

/* CSV with the header row "t,q...,q_dot...,T,U,E" and one row per point,
 * numbers with 17 significant digits (they read back exactly). */
SD_API sd_status sd_trajectory_csv(const sd_trajectory *tr, sd_buf *out);

/* A standalone SVG document: three stacked panels (coordinates, velocities,
 * energy T, U, E) sharing the time axis, each with axis labels from the
 * model's names and units (rad, m; rad/s, m/s; J), ticks at round numbers,
 * and a legend.  Each series is one <polyline> of all npoints points up
 * to 2001; longer runs keep every k-th point, k = ceil((npoints-1)/2000),
 * and the last one.  Text
 * elements carry their text also in an aria-label attribute. */
SD_API sd_status sd_trajectory_svg(const sd_trajectory *tr, sd_buf *out);

/* ------------------------------------------------------------------------ */
/* Linearization (src/control)                                               */

/* Symbolic inverse of M only up to this many coordinates; above it
 * sd_linearize works numerically (lin->symbolic == 0) and needs a value
 * for every parameter (given or default). */
#define SD_LIN_SYMBOLIC_MAX 4

typedef struct sd_lin_opts {
    /* The point q*: coordinate names and values (exact expressions such as
     * pi; parameters allowed).  Unlisted coordinates are 0; qd* = 0. */
    size_t nat;
    const sd_named_value *at;
    /* Input at the point, tau* (constant expressions); unlisted 0. */
    size_t ntau;
    const sd_named_value *tau;
    /* Coordinates that are inputs (columns of B); NULL/0: the model's
     * actuated coordinates. */
    size_t ninputs;
    const char *const *inputs;
    /* Parameter values; with numeric != 0 the result is numeric (unlisted
     * parameters take their defaults; none is SD_EINVAL). */
    size_t nparams;
    const sd_named_value *params;
    int numeric;
} sd_lin_opts;

/* x = (q, qd), u = tau:  dx = A dx + B du about the equilibrium. */
typedef struct sd_linearization {
    sd_ctx *ctx;
    size_t n;          /* coordinates; A is 2n x 2n, B is 2n x n (row-major) */
    int symbolic;      /* 1: A and B hold expressions; 0: only Anum/Bnum */
    sd_expr **A, **B;  /* symbolic == 1 only, simplified */
    double *Anum, *Bnum; /* numeric == 1 or symbolic == 0 */
    int *is_input;     /* n flags: columns of B that are inputs */
} sd_linearization;

/* Checks the equilibrium G(q*) + D(q*, 0) = tau* (else SD_EINVAL listing
 * each coordinate's residual) and linearizes.  Returns NULL on error. */
SD_API sd_linearization *sd_linearize(const sd_dynamics *d, const sd_lin_opts *opts);
SD_API void sd_linearization_free(sd_linearization *lin); /* NULL allowed */

/* `A[i,j] = expr` and `B[i,j] = expr` lines (indices from 1, every entry),
 * or with opts->format SD_FORMAT_LATEX two amsmath bmatrix equations (NULL
 * opts: the lines). */
SD_API sd_status sd_linearization_print(const sd_linearization *lin, const sd_print_opts *opts,
                                        sd_buf *out);

/* ------------------------------------------------------------------------ */
/* Derivatives of the dynamics (src/control/derivatives.c)                   */

/* The partial derivatives of the inverse dynamics
 *     tau(q, qd, qdd) = M qdd + C qd + G + D
 * with respect to q and qd: dtau_dq[i*n + j] = d tau_i / d q_j, likewise
 * dtau_dqd (d tau / d qdd is M itself).  Symbolic, from the core's memoised
 * sd_expr_diff (expressions of q, qd, qdd and the parameters, not
 * simplified: they share their subexpressions as a DAG).  Owned by the
 * struct; the evaluator below is compiled on first use.  NULL on error. */
typedef struct sd_dynamics_derivatives {
    sd_ctx *ctx;
    const sd_dynamics *d; /* borrowed */
    size_t n;
    sd_expr **dtau_dq, **dtau_dqd;
    void *eval_; /* internal */
} sd_dynamics_derivatives;
SD_API sd_dynamics_derivatives *sd_dynamics_derivatives_new(const sd_dynamics *d);
SD_API void sd_dynamics_derivatives_free(sd_dynamics_derivatives *dd); /* NULL allowed */

/* Numeric values at (q, qd, qdd) with params[i] the value of model
 * parameter i (sd_system_param gives a system's); n x n outputs, row-major. */
SD_API sd_status sd_dynamics_inverse_derivatives_eval(sd_dynamics_derivatives *dd,
                                                      const double *params, const double *q,
                                                      const double *qd, const double *qdd,
                                                      double *dtau_dq, double *dtau_dqd);

/* Forward dynamics qdd = M^-1 (tau - C qd - G - D) at (q, qd, tau) and its
 * derivatives dqdd/dx = -M^-1 dtau/dx (evaluated at that qdd), with M^-1.
 * qdd and Minv may be NULL.  M not positive definite is SD_EDOMAIN. */
SD_API sd_status sd_dynamics_forward_derivatives_eval(sd_dynamics_derivatives *dd,
                                                      const double *params, const double *q,
                                                      const double *qd, const double *tau,
                                                      double *qdd, double *dqdd_dq,
                                                      double *dqdd_dqd, double *Minv);

#ifdef __cplusplus
}
#endif

#endif /* SYMDYN_SIM_H */
