/*
 * symdyn/expr.h -- the computer-algebra core of symdyn.
 *
 * An sd_ctx owns every expression node.  Nodes are immutable and hash-consed:
 * two structurally equal expressions built in the same context are the same
 * pointer, so `a == b` is structural equality and pointers are valid keys for
 * memo tables.  Nodes are never freed one by one; sd_ctx_free() releases all.
 *
 * Error model (SQLite/Lua style): the context keeps a sticky status.  Every
 * builder accepts NULL arguments and returns NULL if any argument is NULL or
 * if it fails (out of memory, node budget exceeded, overflow that cannot be
 * promoted, domain error such as symbolic division by zero).  A nested
 * expression therefore needs one NULL check at the end; sd_ctx_status() and
 * sd_ctx_errmsg() then say what went wrong.  The library never prints and
 * never aborts.  Once the status is not SD_OK every builder returns NULL until
 * sd_ctx_clear_error() is called.
 *
 * Canonical forms (what the builders guarantee, see src/expr/expr_internal.h):
 *  - numbers are exact rationals (int64 numerator/denominator, denominator > 0,
 *    lowest terms) or finite doubles ("reals"); an exact result that would
 *    overflow 64 bits is promoted to a real, never wrapped;
 *  - sums are flattened, like terms merged, zero terms dropped, terms sorted
 *    in a structural total order (never pointer or hash order);
 *  - products likewise, with powers of like bases merged; a - b is
 *    a + (-1)*b and a / b is a * b^-1.
 *
 * Thread safety: a context may be used by one thread at a time; distinct
 * contexts are independent (the library has no global state).
 *
 * API conventions, the same in every public header (model.h, codegen.h):
 *  - One error channel: the context's sticky status and message
 *    (sd_ctx_status, sd_ctx_errmsg, sd_ctx_error_pos).  A function returns
 *    an sd_status, or, where it returns something else, NULL (an object, an
 *    expression) or -1 (an index; the "error" of a yes/no answer such as
 *    sd_expr_equal's 1/0/-1), and the status then says why.  Nothing is
 *    printed, nothing aborts.  One exception is kept for compatibility:
 *    sd_expr_eval's "no value for symbol" leaves the status alone and is
 *    reported by sd_expr_eval_errmsg (an unbound symbol is an answer about
 *    the caller's bindings, not a failure of the context).
 *  - Options: an options struct may be NULL; a zeroed one means the same,
 *    the defaults (every field's 0 is its default).  A choice of how to
 *    work is a field of such a struct, never an int flag among the
 *    arguments (sd_print_opts: text or LaTeX; sd_latex_opts: a whole
 *    document; sd_codegen_opts: float), so that it has a name at the call
 *    and a field can be added with 0 meaning "as before".
 *  - Arguments: the object worked on first, inputs next, then the options,
 *    outputs last (an sd_buf to append to, an array or struct to fill),
 *    the printers sd_print_text / _latex / _c / _c_number too (they took
 *    the buffer first before 0.2; an old call passes an sd_buf * where an
 *    sd_expr * is now, which every C compiler reports).
 *  - const: an input the function only reads is const.  Expressions are
 *    immutable through every handle, so an inspector that takes a
 *    `const sd_expr *` returns the plain `sd_expr *` of a child: the node is
 *    no more writable for it.  Everything else a const input yields is const.
 *  - NULL: builders accept NULL arguments and return NULL (so a nested
 *    expression needs one check); free functions take the object alone and
 *    accept NULL; an inspector given NULL returns 0 / NULL / SD_NUM's zero
 *    value as documented at it; a NULL required argument of any other
 *    function is SD_EINVAL (with the message in the context where the
 *    function can reach one).
 *  - Lifetimes: nodes, symbols' names and memo tables live until
 *    sd_ctx_free; an object (sd_model, sd_dynamics, sd_buf) lives until its
 *    own free function and must not outlive its context; a returned string
 *    belongs to the object that returned it and lives as long as it
 *    (sd_ctx_errmsg: until the next error or sd_ctx_clear_error).
 *  - Old names: where a call had to change, either every old call still
 *    means the same (a literal 0 for a flag is the NULL options, the
 *    defaults, as 0 was) or a C compiler must report it (an argument more
 *    or fewer, an int where a pointer is now) and the name stays; or the
 *    function got a new name and the old one stays as an SD_DEPRECATED
 *    wrapper that means what it meant.  docs/api.md, "Changes in 0.2",
 *    lists them.
 */
#ifndef SYMDYN_EXPR_H
#define SYMDYN_EXPR_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(_WIN32) && defined(SYMDYN_SHARED_BUILD)
#define SD_API __declspec(dllexport)
#elif defined(__GNUC__)
#define SD_API __attribute__((visibility("default")))
#else
#define SD_API
#endif

/* Marks an old name kept for its callers: they compile and run as before,
 * with a warning that names the replacement (docs/api.md, "Changes in 0.2"). */
#if defined(__GNUC__)
#define SD_DEPRECATED(msg) __attribute__((deprecated(msg)))
#else
#define SD_DEPRECATED(msg)
#endif

/* ------------------------------------------------------------------------ */
/* Status codes                                                              */

typedef enum sd_status {
    SD_OK = 0,
    SD_ENOMEM,    /* an allocation failed */
    SD_EBUDGET,   /* the node budget (sd_ctx_set_node_budget) was exceeded */
    SD_EOVERFLOW, /* a computed number cannot be represented (e.g. the real 1e300*1e300, or
                   * exp of a large real); a literal out of range (1e999) is SD_EPARSE */
    SD_EDOMAIN,   /* division by zero, log(0), 0^-1, ... */
    SD_EPARSE,    /* syntax error; sd_ctx_error_pos() gives the position */
    SD_EINVAL,    /* an invalid argument (unknown symbol, bad model, ...) */
    SD_EIO        /* reading or writing a file failed */
} sd_status;

/* ------------------------------------------------------------------------ */
/* Context                                                                   */

typedef struct sd_ctx sd_ctx;
typedef struct sd_expr sd_expr;

/*
 * Allocator callback, as Lua's lua_Alloc: with nsize == 0 it frees ptr
 * (osize is the size it was allocated with) and returns NULL; otherwise it
 * behaves like realloc(ptr, nsize) and returns NULL on failure (ptr is then
 * left untouched).  ptr is NULL for a fresh allocation.
 */
typedef void *(*sd_alloc_fn)(void *ud, void *ptr, size_t osize, size_t nsize);

/* A new context.  alloc may be NULL for malloc/realloc/free (the context
 * then keeps small freed blocks for its own reuse, up to 256 KB, until
 * sd_ctx_free).  Returns NULL only if the context itself cannot be
 * allocated. */
SD_API sd_ctx *sd_ctx_new(sd_alloc_fn alloc, void *ud);

/* Frees the context and every node, memo table and string it owns.  NULL is
 * allowed.  Every sd_expr pointer of the context is invalid afterwards. */
SD_API void sd_ctx_free(sd_ctx *ctx);

/* Maximum number of distinct nodes the context may hold; 0 means no limit.
 * The default is SD_DEFAULT_NODE_BUDGET.  Exceeding it sets SD_EBUDGET. */
#define SD_DEFAULT_NODE_BUDGET ((size_t)20000000)
SD_API void sd_ctx_set_node_budget(sd_ctx *ctx, size_t max_nodes);
SD_API size_t sd_ctx_node_count(const sd_ctx *ctx);

/* Sticky status and message of the first error since the last clear.  The
 * message is owned by the context and valid until the next clear or error;
 * it is "" when the status is SD_OK.  Out-of-memory never needs memory to be
 * reported. */
SD_API sd_status sd_ctx_status(const sd_ctx *ctx);
SD_API const char *sd_ctx_errmsg(const sd_ctx *ctx);
/* 1-based line and column of the last parse error (0, 0 when none). */
SD_API void sd_ctx_error_pos(const sd_ctx *ctx, int *line, int *col);
SD_API void sd_ctx_clear_error(sd_ctx *ctx);
/* Records an error (first one wins) with a printf-style message; returns
 * status.  For layers built on the core (model reader, code generators). */
SD_API sd_status sd_ctx_error(sd_ctx *ctx, sd_status status, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
/* Same, with a source position (1-based line and column) that
 * sd_ctx_error_pos() reports. */
SD_API sd_status sd_ctx_error_at(sd_ctx *ctx, sd_status status, int line, int col,
                                 const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 5, 6)))
#endif
    ;

/* Memory from the context's allocator, for layers built on the core.
 * sd_ctx_alloc returns NULL (and sets SD_ENOMEM) on failure.  sd_ctx_dealloc
 * and sd_ctx_realloc take the size the block was allocated with (or last
 * reallocated to): a small block goes back to the context's lists by that
 * size.  NULL is allowed. */
SD_API void *sd_ctx_alloc(sd_ctx *ctx, size_t size);
SD_API void *sd_ctx_realloc(sd_ctx *ctx, void *ptr, size_t osize, size_t nsize);
SD_API void sd_ctx_dealloc(sd_ctx *ctx, void *ptr, size_t size);

/* ------------------------------------------------------------------------ */
/* Node kinds and inspection                                                 */

typedef enum sd_kind {
    SD_NUM = 0, /* exact rational */
    SD_REAL,    /* finite double constant */
    SD_CONST,   /* named exact constant: pi */
    SD_SYM,     /* symbol */
    SD_FUNC,    /* f(arg) */
    SD_POW,     /* base ^ exponent with an exponent that is not a number */
    SD_MUL,     /* coef * prod base_i ^ exp_i */
    SD_ADD      /* coef + sum coeff_i * term_i */
} sd_kind;

typedef enum sd_fn {
    SD_FN_SIN = 0,
    SD_FN_COS,
    SD_FN_TAN,
    SD_FN_EXP,
    SD_FN_LOG,
    SD_FN_SQRT, /* only as a parser/printer name: sqrt(x) builds x^(1/2) */
    SD_FN_ABS,
    SD_FN_SIGN,
    SD_FN_COUNT
} sd_fn;

SD_API sd_kind sd_expr_kind(const sd_expr *e);

/* SD_NUM: numerator and denominator (den > 0, lowest terms). */
SD_API void sd_expr_num_value(const sd_expr *e, int64_t *num, int64_t *den);
/* SD_NUM, SD_REAL or SD_CONST: the value as a double. */
SD_API double sd_expr_number_to_double(const sd_expr *e);
/* 1 if e is SD_NUM or SD_REAL. */
SD_API int sd_expr_is_number(const sd_expr *e);
/* 1 if e is the exact number num/den. */
SD_API int sd_expr_is_rational(const sd_expr *e, int64_t num, int64_t den);
SD_API int sd_expr_is_zero(const sd_expr *e);
SD_API int sd_expr_is_one(const sd_expr *e);
/* 1 if e is a number < 0. */
SD_API int sd_expr_is_negative_number(const sd_expr *e);

/* SD_SYM, SD_CONST: the name (owned by the context). */
SD_API const char *sd_expr_name(const sd_expr *e);

/* SD_FUNC: the function and its argument. */
SD_API sd_fn sd_expr_fn(const sd_expr *e);
SD_API const char *sd_fn_name(sd_fn fn);
SD_API sd_expr *sd_expr_fn_arg(const sd_expr *e);

/* SD_POW: base and exponent. */
SD_API sd_expr *sd_expr_pow_base(const sd_expr *e);
SD_API sd_expr *sd_expr_pow_exp(const sd_expr *e);

/* SD_ADD: the constant term (a number, may be 0) and pairs
 * (coefficient_i, term_i) meaning sum coefficient_i * term_i; coefficients are
 * nonzero numbers, terms are not numbers, not sums, and not products with a
 * coefficient other than 1.
 * SD_MUL: the numeric coefficient (nonzero) and pairs (exponent_i, base_i)
 * meaning prod base_i ^ exponent_i; exponents are nonzero numbers, bases are
 * not numbers and not products.
 * Pairs are sorted by term/base in the structural order. */
SD_API sd_expr *sd_expr_coef(const sd_expr *e);
SD_API size_t sd_expr_npairs(const sd_expr *e);
SD_API sd_expr *sd_expr_pair_num(const sd_expr *e, size_t i);  /* coefficient or exponent */
SD_API sd_expr *sd_expr_pair_expr(const sd_expr *e, size_t i); /* term or base */

/* Structural total order: <0, 0, >0.  Independent of pointers, hashes and
 * creation order, so sorted output is identical on every run. */
SD_API int sd_expr_cmp(const sd_expr *a, const sd_expr *b);

/* Number of distinct nodes reachable from e (DAG size). */
SD_API size_t sd_expr_dag_size(sd_ctx *ctx, const sd_expr *e);
/* Same over several roots, nodes shared between them counted once. */
SD_API size_t sd_expr_dag_size_n(sd_ctx *ctx, size_t n, sd_expr *const *roots);

/* 1 if symbol sym occurs in e, 0 if not (memoised per node; O(1) after the
 * first call for a node). */
SD_API int sd_expr_has(sd_ctx *ctx, const sd_expr *e, const sd_expr *sym);

/* ------------------------------------------------------------------------ */
/* Builders.  All return NULL on error (see the error model above).          */

SD_API sd_expr *sd_expr_int(sd_ctx *ctx, int64_t v);
/* num/den in lowest terms; den == 0 is SD_EDOMAIN. */
SD_API sd_expr *sd_expr_rational(sd_ctx *ctx, int64_t num, int64_t den);
/* A floating-point constant; not finite is SD_EOVERFLOW.  A real is never
 * turned into an exact rational (0.5 stays the real 0.5; the parser reads the
 * literal 0.5 as the exact 1/2, see sd_parse). */
SD_API sd_expr *sd_expr_real(sd_ctx *ctx, double v);
/* The exact constant pi. */
SD_API sd_expr *sd_expr_pi(sd_ctx *ctx);
/* The symbol with this name (interned: same name, same node).  Names are
 * non-empty [A-Za-z_][A-Za-z0-9_]* ; anything else is SD_EINVAL. */
SD_API sd_expr *sd_expr_sym(sd_ctx *ctx, const char *name);

SD_API sd_expr *sd_expr_add(sd_ctx *ctx, sd_expr *a, sd_expr *b);
SD_API sd_expr *sd_expr_sub(sd_ctx *ctx, sd_expr *a, sd_expr *b);
SD_API sd_expr *sd_expr_mul(sd_ctx *ctx, sd_expr *a, sd_expr *b);
SD_API sd_expr *sd_expr_div(sd_ctx *ctx, sd_expr *a, sd_expr *b);
SD_API sd_expr *sd_expr_neg(sd_ctx *ctx, sd_expr *a);
/* Sum / product of n expressions (n == 0 gives 0 / 1).  NULL entries make
 * the result NULL.  Much faster than repeated binary calls for large n. */
SD_API sd_expr *sd_expr_add_n(sd_ctx *ctx, size_t n, sd_expr *const *terms);
SD_API sd_expr *sd_expr_mul_n(sd_ctx *ctx, size_t n, sd_expr *const *factors);
/* a * b where b is scaled by the number k (convenience: k*a). */
SD_API sd_expr *sd_expr_scale(sd_ctx *ctx, sd_expr *k, sd_expr *a);
/* base ^ exponent.  Numeric exponents are merged into products; x^0 = 1;
 * 0^negative is SD_EDOMAIN.  (x^a)^b is merged only where that is exact
 * (integer b, or the base known positive). */
SD_API sd_expr *sd_expr_pow(sd_ctx *ctx, sd_expr *base, sd_expr *exponent);
SD_API sd_expr *sd_expr_powi(sd_ctx *ctx, sd_expr *base, int64_t exponent);
SD_API sd_expr *sd_expr_sqrt(sd_ctx *ctx, sd_expr *a);
/* f(arg), with exact special values folded: sin(0) = 0, cos(0) = 1,
 * sin/cos/tan of rational multiples of pi with rational values, exp(0) = 1,
 * log(1) = 0, odd/even symmetry (sin(-x) = -sin(x), cos(-x) = cos(x)),
 * functions of reals evaluated to reals.  log(0) is SD_EDOMAIN. */
SD_API sd_expr *sd_expr_func(sd_ctx *ctx, sd_fn fn, sd_expr *arg);
SD_API sd_expr *sd_expr_sin(sd_ctx *ctx, sd_expr *a);
SD_API sd_expr *sd_expr_cos(sd_ctx *ctx, sd_expr *a);

/* ------------------------------------------------------------------------ */
/* Calculus and substitution                                                 */

/* d e / d sym (sym must be an SD_SYM).  Memoised per (node, sym) in the
 * context: differentiating a DAG gives a DAG, and asking twice returns the
 * same node at O(1).  d|x|/dx = sign(x); d sign(x)/dx = 0. */
SD_API sd_expr *sd_expr_diff(sd_ctx *ctx, sd_expr *e, sd_expr *sym);

/* Declares that the time derivative of symbol q is symbol qd (e.g. theta1 ->
 * theta1_dot -> theta1_ddot).  Symbols without a declared derivative are
 * constant in time.  Declaring a second, different derivative for the same
 * symbol is SD_EINVAL. */
SD_API sd_status sd_expr_set_time_derivative(sd_ctx *ctx, sd_expr *q, sd_expr *qd);
/* The declared time derivative of q, or NULL (no error) if none. */
SD_API sd_expr *sd_expr_time_derivative_of(sd_ctx *ctx, const sd_expr *q);
/* Total time derivative d e/dt = sum over symbols s of de/ds * ds/dt, with
 * ds/dt from sd_expr_set_time_derivative.  Memoised per node. */
SD_API sd_expr *sd_expr_dt(sd_ctx *ctx, sd_expr *e);

/* e with from[i] replaced by to[i] (simultaneously).  from[i] may be any
 * node (usually symbols).  Memoised within the call: the result is a DAG. */
SD_API sd_expr *sd_expr_subs(sd_ctx *ctx, sd_expr *e, size_t n, sd_expr *const *from,
                             sd_expr *const *to);

/* Numeric value of e with symbols syms[i] set to vals[i].  pi has its value.
 * Returns SD_OK and *out, or SD_EINVAL if a symbol of e has no value (the
 * message names it).  Does not set the context's sticky status for a missing
 * symbol; it does on out of memory.  Non-finite results (1/0) give inf/nan in
 * *out and SD_OK: evaluation is IEEE arithmetic. */
SD_API sd_status sd_expr_eval(sd_ctx *ctx, sd_expr *e, size_t n, sd_expr *const *syms,
                              const double *vals, double *out);

/* Several roots at once, sharing the work on common subexpressions. */
SD_API sd_status sd_expr_eval_n(sd_ctx *ctx, size_t nroots, sd_expr *const *roots, size_t n,
                                sd_expr *const *syms, const double *vals, double *out);

/* ------------------------------------------------------------------------ */
/* Expansion and simplification (src/expr/normal.c, compact.c)              */

/* Distributes products over sums and expands positive integer powers of
 * sums, recursively (also inside function arguments).  Memoised per call. */
SD_API sd_expr *sd_expr_expand(sd_ctx *ctx, sd_expr *e);

/* The trigonometric-polynomial normal form: sin/cos of sums and integer
 * multiples expanded into sin/cos of single atoms (angle-sum and multiple-
 * angle identities, exact special values of pi multiples), tan = sin/cos,
 * everything expanded, and sin(x)^2 rewritten as 1 - cos(x)^2, so that each
 * monomial has sin(x) to the power 0 or 1.  Two expressions that are equal as
 * polynomials in sin/cos of their atoms (and other symbols) have the same
 * normal form; in particular an expression that is identically zero for that
 * reason normalises to the number 0.  Non-polynomial parts (x^-1 of a sum,
 * sqrt, exp, log, abs, ...) are treated as opaque atoms after normalising
 * their arguments.  Deterministic. */
SD_API sd_expr *sd_expr_normal(sd_ctx *ctx, sd_expr *e);

/* As sd_expr_normal, but gives up and returns e itself (no error) as soon as
 * an intermediate polynomial would have more than max_terms terms: the way
 * to "simplify where it pays" on 6- and 7-joint arms, whose fully expanded
 * entries explode. */
SD_API sd_expr *sd_expr_normal_bounded(sd_ctx *ctx, sd_expr *e, size_t max_terms);

/* 1 if a and b are equal (normal(a - b) is 0), 0 if not, -1 on error.  A
 * NULL a or b gives -1 and leaves the status as it is (NULL means an earlier
 * builder failed, and that failure set the status). */
SD_API int sd_expr_equal(sd_ctx *ctx, sd_expr *a, sd_expr *b);

/* A compact, readable form equal to e, for printing: the normal form,
 * products of sin/cos recombined into sin/cos of angle sums where that makes
 * fewer terms (c1*c2 - s1*s2 -> cos(q1 + q2)), terms collected by their
 * dependence on the symbols in `state` (e.g. coordinates and velocities; may
 * be NULL/0 for "all symbols") and common factors of the coefficients
 * factored out: the 2-link arm's M11 becomes
 * (m1 + m2)*a1^2 + m2*a2^2 + 2*m2*a1*a2*cos(theta2).  With a state, the
 * terms of one coefficient up to a rational factor print behind it once
 * where that is shorter (k*(q1 - q2), M*g*l*(1 - cos(q))), quadratic forms
 * that are squares of linear forms as squares (1/2*k*(q1 - q2)^2), 1 - cos^2
 * as sin^2, and an entry has either multiples of an angle (cos(2*q2)) or
 * products of its sine and cosine, whichever prints shorter, not both. */
SD_API sd_expr *sd_expr_compact(sd_ctx *ctx, sd_expr *e, size_t nstate,
                                sd_expr *const *state);

/* ------------------------------------------------------------------------ */
/* Text buffers (printers write into these)                                  */

/* A growable string using the context's allocator.  On allocation failure
 * `failed` is set, the context's status is SD_ENOMEM, and further appends do
 * nothing.  data is always NUL-terminated when len > 0 or after any append. */
typedef struct sd_buf {
    sd_ctx *ctx;
    char *data;
    size_t len, cap;
    int failed;
} sd_buf;

SD_API void sd_buf_init(sd_buf *b, sd_ctx *ctx);
SD_API void sd_buf_free(sd_buf *b);
SD_API void sd_buf_puts(sd_buf *b, const char *s);
SD_API void sd_buf_putn(sd_buf *b, const char *s, size_t n);
SD_API void sd_buf_printf(sd_buf *b, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
/* A double with the fewest significant digits (at most 17) that read back as
 * the same double (0.1, not 0.10000000000000001), '.' as decimal point
 * whatever the locale, and always a '.' or exponent so that it reads back
 * as a real. */
SD_API void sd_buf_put_double(sd_buf *b, double v);

/* ------------------------------------------------------------------------ */
/* Parser (src/expr/parse.c)                                                 */

/*
 * Grammar:
 *   expr    = term { ("+" | "-") term }
 *   term    = unary { ("*" | "/") unary }
 *   unary   = ("-" | "+") unary | power
 *   power   = primary [ "^" unary ]            (right associative: 2^3^2 = 2^9)
 *   primary = number | ident | ident "(" expr { "," expr } ")" | "(" expr ")"
 *   number  = digits [ "." digits ] [ ("e"|"E") ["+"|"-"] digits ]  | "." digits ...
 *   ident   = [A-Za-z_][A-Za-z0-9_]*
 * Decimal literals are exact: 0.25 is 1/4, 1e-3 is 1/1000; a literal that
 * does not fit an exact 64-bit rational becomes a real; one that overflows a
 * double (1e999) is an error.  `pi` is the exact constant.  Functions: sin
 * cos tan exp log sqrt abs sign.  Whitespace (space, tab, CR, LF) is skipped.
 * Nesting deeper than SD_PARSE_MAX_DEPTH is an error, never a stack overflow.
 */
#define SD_PARSE_MAX_DEPTH 256

/* Called for every identifier that is not a function name or pi: sets *out
 * to the expression it stands for and returns 0, or returns nonzero for an
 * unknown name (the parser then reports "unknown symbol 'name'").  The name
 * is not NUL-terminated. */
typedef int (*sd_resolve_fn)(void *ud, const char *name, size_t len, sd_expr **out);

typedef struct sd_parse_opts {
    sd_resolve_fn resolve; /* NULL: every identifier is sd_expr_sym(name) */
    void *resolve_ud;
    int line, col;         /* position of text[0], for messages; 0 means 1 */
    size_t max_len;        /* 0: SD_PARSE_MAX_LEN */
} sd_parse_opts;
#define SD_PARSE_MAX_LEN ((size_t)1 << 20)

/* Parses text[0..len) as one expression (the whole text must be consumed).
 * On error returns NULL, the status is SD_EPARSE (or SD_ENOMEM, ...), the
 * message says what is wrong and sd_ctx_error_pos() gives line and column.
 * opts may be NULL. */
SD_API sd_expr *sd_parse(sd_ctx *ctx, const char *text, size_t len, const sd_parse_opts *opts);

/* ------------------------------------------------------------------------ */
/* Printers (src/expr/print_*.c).  Each appends to buf; return SD_OK or the
 * error status (NULL e is SD_EINVAL).                                       */

/* Plain infix text that sd_parse reads back to the same node for every exact
 * expression: `^` for powers, exact rationals as a/b.  Reals print with 17
 * significant digits, which sd_parse reads as the exact decimal they show
 * (within 1 ulp of the real, but an exact number, not a real node): the
 * text syntax has no literal for "floating-point". */
SD_API sd_status sd_print_text(const sd_expr *e, sd_buf *buf);

/* LaTeX (amsmath): theta1 -> \theta_{1}, I_m -> I_{m}, theta1_dot ->
 * \dot{\theta}_{1}, theta1_ddot -> \ddot{\theta}_{1}, \frac{}{}, \sin,
 * sin(x)^2 as \sin^{2}\theta, products without \cdot. */
SD_API sd_status sd_print_latex(const sd_expr *e, sd_buf *buf);

/* C expressions.  The caller maps symbols to C lvalues; functions print as
 * math.h calls with the `f` suffix for float (sinf). */
typedef struct sd_c_opts {
    int use_float; /* literals with f suffix, sinf/cosf/sqrtf/... */
    /* Returns the C text for a symbol, or NULL if unknown (error). */
    const char *(*sym_name)(void *ud, const sd_expr *sym);
    void *ud;
} sd_c_opts;
SD_API sd_status sd_print_c(const sd_expr *e, const sd_c_opts *opts, sd_buf *buf);
/* A numeric literal in C syntax: integers as 3.0, rationals whose
 * denominator is 2^a 5^b as their exact decimal, other rationals as
 * (n.0/d.0), reals and pi with 17 digits, a negative one in parentheses,
 * with the float suffix when opts->use_float is set (opts may be NULL:
 * double; sym_name is not used).  A num that is no number (SD_NUM,
 * SD_REAL, pi) is SD_EINVAL. */
SD_API sd_status sd_print_c_number(const sd_expr *num, const sd_c_opts *opts, sd_buf *buf);

/* The listings of results that come as text or LaTeX (sd_kinematics_emit,
 * sd_base_emit_beta, sd_linearization_print). */
typedef enum sd_format {
    SD_FORMAT_TEXT = 0, /* lines in the syntax of sd_parse (the default) */
    SD_FORMAT_LATEX     /* amsmath LaTeX */
} sd_format;
typedef struct sd_print_opts {
    sd_format format; /* another value is SD_EINVAL */
} sd_print_opts;

/* ------------------------------------------------------------------------ */
/* Additions of the core                                                     */

/* The message of the last sd_expr_eval / sd_expr_eval_n that did not return
 * SD_OK (e.g. "no value for symbol 'q1'"), "" after a successful one.  The
 * sticky status is not set for a missing symbol, so this is where its name
 * is reported.  Owned by the context. */
SD_API const char *sd_expr_eval_errmsg(const sd_ctx *ctx);

/* Operation counts of evaluating expressions as generated code: of one
 * generated function (sd_codegen_stats) or of any roots
 * (sd_codegen_count_ops).  Declared here, below the emitters, because
 * derivation chooses among forms by these figures too. */
typedef struct sd_op_counts {
    size_t add;  /* additions and subtractions */
    size_t mul;  /* multiplications (including negations by -1 folded away: not counted) */
    size_t div;  /* divisions */
    size_t call; /* calls to math.h functions (sin, cos, sqrt, ...) */
} sd_op_counts;

#ifdef __cplusplus
}
#endif

#endif /* SYMDYN_EXPR_H */
