/*
 * symdyn/codegen.h -- the C code generator: a firmware-ready header of
 * derived dynamics and the operation counts of its functions (src/codegen).
 *
 * Conventions: those of symdyn/expr.h.  Every emitter takes the dynamics
 * first and appends to an sd_buf given last, and returns SD_OK or an error
 * status with the message in the dynamics' context; NULL or zeroed options
 * are the defaults.  The dynamics (and so its model) must stay alive for
 * the call; nothing is kept after it.  On error the buffer's
 * contents are unspecified: callers write files only after SD_OK, so no
 * partial output ever reaches a user.  Output is deterministic: the same
 * dynamics give byte-identical text on every run, machine and locale.
 */
#ifndef SYMDYN_CODEGEN_H
#define SYMDYN_CODEGEN_H

#include "symdyn/model.h"
/* The text and LaTeX listings (sd_emit_text, sd_emit_latex) have their own
 * header now; it is included here so that callers of the old one still
 * compile. */
#include "symdyn/emit.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct sd_codegen_opts {
    const char *prefix;     /* identifier prefix; NULL: the model name, lower case */
    int use_float;          /* 1: NAME_REAL defaults to float, literals get 'f' */
    const char *source;     /* model file name for the banner; NULL: none */
    int libm_trig;          /* 1: sin/cos of the coordinates by <math.h>'s sin and cos;
                             * 0 (default): by the header's own NAME_sincos kernel,
                             * faster than libm's and independent of it, within
                             * 3 ulp (docs/generated-code.md) */
    int assume_wrapped;     /* 1: the caller promises every angle passed to the kernel is
                             * in [-2 pi, 2 pi]: no range check, no <math.h> fallback
                             * (checked by NAME_ASSERT in builds without NDEBUG,
                             * docs/firmware.md); 0 (default): any angle.  No effect
                             * with libm_trig */
    int target;             /* the target class of the flash and stack estimates of
                             * sd_codegen_stats: SD_TARGET_CORTEX_M4F (0, default) or
                             * SD_TARGET_CORTEX_M0; does not change the header */
    /* The header's optional functions (0: left out, so that headers do not
     * grow; docs/generated-code.md), emitted after the fixed ones: */
    int derivatives;        /* 1: NAME_inverse_dynamics_derivatives and
                             * NAME_forward_dynamics_derivatives */
    const char *frames;     /* NULL: no kinematics functions; "": those of the
                             * leaf frames (no other frame's parent); else a
                             * comma-separated list of frame names:
                             * NAME_pose_<f>, NAME_jacobian_<f>,
                             * NAME_jacobian_dot_qd_<f> (an unknown name is
                             * SD_EINVAL, the message lists the frames) */
    int regressor;          /* 1: NAME_regressor, NAME_regressor_tau0,
                             * NAME_std_params, NAME_base_regressor,
                             * NAME_base_params, NAME_NSTD, NAME_NBASE */
    size_t max_inline_ops;  /* the inline budget: a function of more operations (adds,
                             * multiplications, divisions) declares its temporaries
                             * as variables it reuses once a value is dead, instead
                             * of one constant each, so that big trees give headers
                             * of about 25 bytes per operation instead of 50 (same
                             * operations, about the same compiled code; docs/generated-code.md).
                             * 0: SD_CODEGEN_MAX_INLINE_OPS; SIZE_MAX: never */
} sd_codegen_opts;

/* The default inline budget: above every function of the arms and
 * examples, below the big functions of 30-joint trees. */
#define SD_CODEGEN_MAX_INLINE_OPS 2500

/* Target classes of the estimates (docs/firmware.md): an M4F has a single
 * precision FPU (double is done in software there), an M0 has none. */
enum { SD_TARGET_CORTEX_M4F = 0, SD_TARGET_CORTEX_M0 = 1, SD_TARGET_COUNT = 2 };

/* One self-contained C99 header with NAME_mass_matrix, NAME_coriolis_matrix,
 * NAME_gravity, NAME_dissipation, NAME_inverse_dynamics,
 * NAME_forward_dynamics, NAME_kinetic_energy, NAME_potential_energy and
 * NAME_default_params (see docs/generated-code.md). */
SD_API sd_status sd_codegen_c(const sd_dynamics *d, const sd_codegen_opts *opts, sd_buf *out);

/* sd_op_counts (operation counts of one generated function) is declared in
 * symdyn/expr.h, next to the expressions it counts. */
typedef struct sd_function_stats {
    const char *name; /* e.g. "mass_matrix" (static string) */
    sd_op_counts ops;
    size_t live;      /* the most temporaries live at once, in the emitted order */
    size_t flash;     /* estimated code bytes of the function on opts->target at -O2
                       * (the kernel's table not included: it is shared) */
    size_t stack;     /* estimated stack bytes of the function on opts->target */
} sd_function_stats;

#define SD_CODEGEN_NFUNCS 8
/* Operation counts of each fixed function, in the order of the header (the
 * optional functions of opts are left out: sd_codegen_stats_n). */
SD_API sd_status sd_codegen_stats(const sd_dynamics *d, const sd_codegen_opts *opts,
                                  sd_function_stats stats[SD_CODEGEN_NFUNCS]);

/* Operation counts of every function of the header opts describes: the
 * SD_CODEGEN_NFUNCS fixed ones, then the optional ones opts asks for (e.g.
 * derivatives), in the order of the header.  Fills the first min(cap,
 * count) entries and sets *count (may be NULL) to the number of functions.
 * A name is a static string or one owned by the dynamics' context. */
SD_API sd_status sd_codegen_stats_n(const sd_dynamics *d, const sd_codegen_opts *opts, size_t cap,
                                    sd_function_stats *stats, size_t *count);

/* Operations the generator's lowering needs to evaluate these roots together
 * (shared work counted once), with exactly the lowering of the emitted code:
 * the same figures sd_codegen_stats reports for a function computing these
 * roots generated with opts (of which only use_float changes these counts;
 * NULL: the defaults, double).  Every symbol counts as an input (a free
 * variable); NULL roots are zeros.  Lets a caller choose among equivalent
 * forms of an expression by what the generator will emit. */
SD_API sd_status sd_codegen_count_ops(sd_ctx *ctx, size_t n, sd_expr *const *roots,
                                      const sd_codegen_opts *opts, sd_op_counts *out);

#ifdef __cplusplus
}
#endif

#endif /* SYMDYN_CODEGEN_H */
