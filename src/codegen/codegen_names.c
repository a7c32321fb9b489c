/*
 * src/codegen/codegen_names.c -- which parameter names the header must
 * rename (p->NAME_): C keywords, the C library's names and macros, the
 * generated code's own names.
 */
#include <string.h>

#include "codegen_internal.h"

static const char *const c_keywords[] = {
    /* C keywords (C99, C11, C23) */
    "auto", "break", "case", "char", "const", "continue", "default", "do", "double", "else",
    "enum", "extern", "float", "for", "goto", "if", "inline", "int", "long", "register",
    "restrict", "return", "short", "signed", "sizeof", "static", "struct", "switch", "typedef",
    "union", "unsigned", "void", "volatile", "while", "_Bool", "_Complex", "_Imaginary",
    "_Alignas", "_Alignof", "_Atomic", "_Generic", "_Noreturn", "_Static_assert",
    "_Thread_local", "bool", "true", "false", "nullptr", "alignas", "alignof", "constexpr",
    "static_assert", "thread_local", "typeof", "typeof_unqual",
    /* names of the generated code */
    "p", "q", "qd", "qdd", "tau", "M", "C", "G", "D", "unused_", NULL};

/* math.h functions (also with an f or l suffix) and macros */
static const char *const math_names[] = {
    "acos", "asin", "atan", "atan2", "cos", "sin", "tan", "acosh", "asinh", "atanh", "cosh",
    "sinh", "tanh", "exp", "exp2", "expm1", "frexp", "ilogb", "ldexp", "log", "log10", "log1p",
    "log2", "logb", "modf", "scalbn", "scalbln", "cbrt", "fabs", "hypot", "pow", "sqrt", "erf",
    "erfc", "lgamma", "tgamma", "ceil", "floor", "nearbyint", "rint", "lrint", "llrint",
    "round", "lround", "llround", "trunc", "fmod", "remainder", "remquo", "copysign", "nan",
    "nextafter", "nexttoward", "fdim", "fmax", "fmin", "fma", "j0", "j1", "jn", "y0", "y1",
    "yn", "gamma", "drem", "finite", "significand", "scalb", "isnan", "isinf", "isfinite",
    "isnormal", "signbit", "fpclassify", "isgreater", "isgreaterequal", "isless",
    "islessequal", "islessgreater", "isunordered", "HUGE_VAL", "HUGE_VALF", "HUGE_VALL",
    "INFINITY", "NAN", "MATH_ERRNO", "MATH_ERREXCEPT", "math_errhandling", "float_t",
    "double_t", "errno", "sincos", "exp10", "pow10", NULL};

/* Macros and keywords of ordinary headers and dialects: a parameter named
 * like one becomes p->NAME_ (the name is expanded before the compiler sees
 * the member).  gcc's gnu dialects predefine asm, linux, unix, i386;
 * <complex.h> I, complex, imaginary; <stdio.h>, <stdlib.h>, <stddef.h>,
 * <assert.h>, <setjmp.h>, <stdarg.h> and, with _GNU_SOURCE, <math.h> the
 * rest. */
static const char *const libc_names[] = {
    "asm", "linux", "unix", "i386", "i486", "i586", "i686", "x86_64", "complex", "imaginary",
    "I", "NULL", "EOF", "BUFSIZ", "FILENAME_MAX", "FOPEN_MAX", "TMP_MAX", "L_tmpnam",
    "L_ctermid", "L_cuserid", "P_tmpdir", "stdin", "stdout", "stderr", "RAND_MAX",
    "MB_CUR_MAX", "MAXFLOAT", "HUGE", "SNAN", "SNANF", "SNANL", "DOMAIN", "SING", "OVERFLOW",
    "UNDERFLOW", "TLOSS", "PLOSS", "X_TLOSS", "DECIMAL_DIG", "assert", "offsetof", "setjmp",
    "longjmp", "va_arg", "va_start", "va_end", "va_copy", "alloca", "static_assert",
    "noreturn", "NDEBUG", "PATH_MAX", "NAME_MAX", "PIPE_BUF", "NZERO", "NL_ARGMAX",
    "NL_TEXTMAX", NULL};

/* Macro-shaped names of the C library's reserved name spaces: E followed by
 * a digit or capital (<errno.h>), the <limits.h>, <float.h>, <stdint.h>,
 * <stdlib.h>, <stdio.h>, <locale.h>, <signal.h> and <inttypes.h> prefixes,
 * and the suffixes of their limits. */
static int is_libc_macro_shape(const char *s)
{
    static const char *const pre[] = {"FLT_",   "DBL_",    "LDBL_",   "INT",   "UINT",
                                      "LONG_",  "ULONG_",  "LLONG_",  "ULLONG_", "SHRT_",
                                      "USHRT_", "CHAR_",   "SCHAR_",  "UCHAR_", "SIZE_",
                                      "PTRDIFF_", "WCHAR_", "WINT_",  "SIG",    "LC_",
                                      "PRI",    "SCN",     "EXIT_",   "SEEK_",  "MB_",
                                      "SYMDYN_", NULL};
    static const char *const suf[] = {"_MAX", "_MIN", "_BIT", "_DIG", "_EPSILON", "_H", NULL};
    size_t i, len = strlen(s);
    for (i = 0; s[i]; i++)
        if (!((s[i] >= 'A' && s[i] <= 'Z') || (s[i] >= '0' && s[i] <= '9') || s[i] == '_'))
            return 0;
    if (s[0] == 'E' && ((s[1] >= 'A' && s[1] <= 'Z') || (s[1] >= '0' && s[1] <= '9'))) return 1;
    for (i = 0; pre[i]; i++)
        if (strncmp(s, pre[i], strlen(pre[i])) == 0) return 1;
    for (i = 0; suf[i]; i++) {
        size_t l = strlen(suf[i]);
        if (len > l && strcmp(s + len - l, suf[i]) == 0) return 1;
    }
    return 0;
}

/* (the first characters compared before the calls: about 300 names for
 * each parameter of the model) */
static int is_reserved(const char *s)
{
    size_t i, len = strlen(s);
    for (i = 0; libc_names[i]; i++)
        if (s[0] == libc_names[i][0] && strcmp(s, libc_names[i]) == 0) return 1;
    if (is_libc_macro_shape(s)) return 1;
    for (i = 0; c_keywords[i]; i++)
        if (s[0] == c_keywords[i][0] && strcmp(s, c_keywords[i]) == 0) return 1;
    for (i = 0; math_names[i]; i++) {
        size_t l;
        if (s[0] != math_names[i][0]) continue;
        l = strlen(math_names[i]);
        if (strcmp(s, math_names[i]) == 0) return 1;
        /* sinf, cosl, ... */
        if (len == l + 1 && (s[l] == 'f' || s[l] == 'l') && strncmp(s, math_names[i], l) == 0)
            return 1;
    }
    /* s1, c2, t0: the generated locals; M_PI, FP_NAN, __x, _X: reserved */
    if ((s[0] == 's' || s[0] == 'c' || s[0] == 't') && s[1]) {
        for (i = 1; s[i] >= '0' && s[i] <= '9'; i++) {
        }
        if (!s[i]) return 1;
    }
    if (strncmp(s, "M_", 2) == 0 || strncmp(s, "FP_", 3) == 0) return 1;
    if (s[0] == '_' && (s[1] == '_' || (s[1] >= 'A' && s[1] <= 'Z'))) return 1;
    return 0;
}

/* The header's own object-like macros: <P>_DOF, <P>_REAL, and with
 * --regressor <P>_NSTD, <P>_NBASE (its include guard is SYMDYN_..., caught
 * by is_reserved; <P>_FRAMES(X) is function-like and cannot expand in
 * p-><P>_FRAMES). */
static int is_own_macro(const char *P, const char *s)
{
    static const char *const own[] = {"_DOF", "_REAL", "_NSTD", "_NBASE", NULL};
    size_t lp = strlen(P), i;
    if (strncmp(s, P, lp) != 0) return 0;
    for (i = 0; own[i]; i++)
        if (strcmp(s + lp, own[i]) == 0) return 1;
    return 0;
}

int sd__cg_reserved_name(const char *P, const char *s) { return is_reserved(s) || is_own_macro(P, s); }
