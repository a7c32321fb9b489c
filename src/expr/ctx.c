/*
 * ctx.c -- the context: allocator, sticky errors, text buffers.
 *
 * Everything a context owns is released by sd_ctx_free through the
 * allocator it was created with; nothing here uses global state.
 */
#include "expr/diag.h"
#include "expr/expr_internal.h"
#include "expr/numfmt.h"

#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* implemented in node.c */
int sd__nodes_init(sd_ctx *ctx);
void sd__nodes_free(sd_ctx *ctx);
void sd__memo_spares_free(sd_ctx *ctx);

static void *default_alloc(void *ud, void *ptr, size_t osize, size_t nsize)
{
    (void)ud;
    (void)osize;
    if (nsize == 0) {
        free(ptr);
        return NULL;
    }
    return realloc(ptr, nsize);
}

/* Under AddressSanitizer every block goes to malloc, so that an overrun of
 * a small block is reported rather than written into a pooled neighbour;
 * and every block freed or reallocated is checked to be freed with the
 * size it was allocated with, which the pool relies on to put it back in
 * its list (malloc ignores the size, so only this check sees a wrong one
 * on the paths the fault-injection test does not take).  (SD_ASAN:
 * expr_internal.h.) */
#ifdef SD_ASAN
#define POOL_DEFAULT 0
size_t __sanitizer_get_allocated_size(const volatile void *p);
void __sanitizer_print_stack_trace(void);

static void check_size(const sd_ctx *ctx, const void *ptr, size_t size)
{
    size_t have;
    if (ctx->alloc != default_alloc || !ptr) return;
    have = __sanitizer_get_allocated_size(ptr);
    if (have == (size ? size : 1)) return;
    fprintf(stderr, "symdyn: a block of %zu bytes freed as %zu bytes\n", have, size);
    __sanitizer_print_stack_trace();
    abort();
}
#else
#define POOL_DEFAULT 1
static void check_size(const sd_ctx *ctx, const void *ptr, size_t size)
{
    (void)ctx;
    (void)ptr;
    (void)size;
}
#endif

sd_ctx *sd_ctx_new(sd_alloc_fn alloc, void *ud)
{
    sd_ctx *ctx;
    /* a caller's allocator sees every request (fault injection counts them) */
    int pooled = !alloc && POOL_DEFAULT;
    if (!alloc) alloc = default_alloc;
    ctx = (sd_ctx *)alloc(ud, NULL, 0, sizeof *ctx);
    if (!ctx) return NULL;
    memset(ctx, 0, sizeof *ctx);
    ctx->pooled = pooled;
    ctx->alloc = alloc;
    ctx->ud = ud;
    ctx->status = SD_OK;
    ctx->budget = SD_DEFAULT_NODE_BUDGET;
    sd__memo_init(&ctx->diff_memo);
    sd__memo_init(&ctx->dt_memo);
    sd__memo_init(&ctx->has_memo);
    sd__memo_init(&ctx->normal_memo);
    sd__memo_init(&ctx->swell_memo);
    sd__memo_init(&ctx->order_memo);
    if (sd__nodes_init(ctx) != 0) {
        sd_ctx_free(ctx);
        return NULL;
    }
    return ctx;
}

static void pool_free(sd_ctx *ctx);

void sd_ctx_free(sd_ctx *ctx)
{
    sd_alloc_fn alloc;
    void *ud;
    if (!ctx) return;
    sd__memo_free(ctx, &ctx->diff_memo);
    sd__memo_free(ctx, &ctx->dt_memo);
    sd__memo_free(ctx, &ctx->has_memo);
    sd__memo_free(ctx, &ctx->normal_memo);
    sd__memo_free(ctx, &ctx->swell_memo);
    sd__memo_free(ctx, &ctx->order_memo);
    sd__memo_spares_free(ctx);
    sd__nodes_free(ctx);
    pool_free(ctx);
    alloc = ctx->alloc;
    ud = ctx->ud;
    alloc(ud, ctx, sizeof *ctx, 0);
}

sd_memo *sd__ctx_order_memo(sd_ctx *ctx) { return &ctx->order_memo; }

void sd_ctx_set_node_budget(sd_ctx *ctx, size_t max_nodes)
{
    if (ctx) ctx->budget = max_nodes;
}

size_t sd_ctx_node_count(const sd_ctx *ctx)
{
    return ctx ? ctx->nnodes : 0;
}

sd_status sd_ctx_status(const sd_ctx *ctx)
{
    return ctx ? ctx->status : SD_EINVAL;
}

const char *sd_ctx_errmsg(const sd_ctx *ctx)
{
    if (!ctx) return "no context";
    return ctx->status == SD_OK ? "" : ctx->errmsg;
}

void sd_ctx_error_pos(const sd_ctx *ctx, int *line, int *col)
{
    if (line) *line = ctx ? ctx->err_line : 0;
    if (col) *col = ctx ? ctx->err_col : 0;
}

void sd_ctx_clear_error(sd_ctx *ctx)
{
    if (!ctx) return;
    ctx->status = SD_OK;
    ctx->errmsg[0] = '\0';
    ctx->err_line = ctx->err_col = 0;
}

/* A message as formatted, before it is fitted into the context's buffer:
 * a list of valid names, a long path and a long name fit. */
#define FORMAT_MAX 8192
/* Words are never cut below this: enough of both ends to tell them apart. */
#define WORD_KEEP 24

static int word_char(char c)
{
    return c != ' ' && c != '\'' && c != '"' && c != ',' && c != '(' && c != ')' && c != '\n';
}

/* msg (len bytes) into out[cap]: as it is when it fits, else the longest
 * words (names, paths, the runs between spaces and quotes) lose their middle
 * to "..." one at a time, so that the reason, made of short words, stays
 * whole; only a message of nothing but long words is cut at the end. */
static void shorten_message(char *msg, size_t len, char *out, size_t cap)
{
    while (len >= cap) {
        size_t i = 0, best = 0, blen = 0, excess = len - (cap - 1), keep, head, tail;
        while (i < len) {
            size_t j = i;
            while (j < len && word_char(msg[j])) j++;
            if (j - i > blen) best = i, blen = j - i;
            i = j > i ? j : i + 1;
        }
        if (blen <= WORD_KEEP) break;
        keep = blen > excess + WORD_KEEP ? blen - excess : WORD_KEEP;
        head = (keep - 3) / 2;
        tail = keep - 3 - head;
        memcpy(msg + best + head, "...", 3);
        memmove(msg + best + head + 3, msg + best + blen - tail, len - (best + blen - tail) + 1);
        len -= blen - keep;
    }
    if (len >= cap) {
        len = cap - 4;
        memcpy(msg + len, "...", 4);
    }
    memcpy(out, msg, len + 1);
}

/* The first error wins.  Out of memory uses a fixed string: formatting could
 * itself need memory in some libcs. */
static sd_status set_error(sd_ctx *ctx, sd_status st, int line, int col, const char *fmt,
                           va_list ap)
#if defined(__GNUC__)
    __attribute__((format(printf, 5, 0)))
#endif
    ;
static sd_status set_error(sd_ctx *ctx, sd_status st, int line, int col, const char *fmt,
                           va_list ap)
{
    if (ctx->status != SD_OK) return ctx->status;
    if (st == SD_OK) return SD_OK;
    ctx->status = st;
    ctx->err_line = line;
    ctx->err_col = col;
    if (st == SD_ENOMEM || !fmt) {
        const char *m = st == SD_ENOMEM ? "out of memory" : "error";
        size_t len = strlen(m);
        memcpy(ctx->errmsg, m, len + 1);
    } else {
        char msg[FORMAT_MAX];
        int n = vsnprintf(msg, sizeof msg, fmt, ap);
        size_t len = n < 0 ? 0 : (size_t)n < sizeof msg ? (size_t)n : sizeof msg - 1;
        msg[len] = '\0';
        shorten_message(msg, len, ctx->errmsg, sizeof ctx->errmsg);
    }
    return st;
}

sd_status sd_ctx_error(sd_ctx *ctx, sd_status status, const char *fmt, ...)
{
    va_list ap;
    sd_status r;
    if (!ctx) return status;
    va_start(ap, fmt);
    r = set_error(ctx, status, 0, 0, fmt, ap);
    va_end(ap);
    return r;
}

sd_status sd_ctx_error_at(sd_ctx *ctx, sd_status status, int line, int col, const char *fmt,
                          ...)
{
    va_list ap;
    sd_status r;
    if (!ctx) return status;
    va_start(ap, fmt);
    r = set_error(ctx, status, line, col, fmt, ap);
    va_end(ap);
    return r;
}

sd_status sd__verror_at_path(sd_ctx *ctx, sd_status status, const char *path, int line, int col,
                             const char *fmt, va_list ap)
{
    char msg[FORMAT_MAX];
    if (!ctx) return status;
    vsnprintf(msg, sizeof msg, fmt, ap);
    return sd_ctx_error_at(ctx, status, line, col, "%s:%d:%d: error: %s", path ? path : "-", line,
                           col, msg);
}

sd_status sd__error_at_path(sd_ctx *ctx, sd_status status, const char *path, int line, int col,
                            const char *fmt, ...)
{
    va_list ap;
    sd_status r;
    va_start(ap, fmt);
    r = sd__verror_at_path(ctx, status, path, line, col, fmt, ap);
    va_end(ap);
    return r;
}

sd_status sd__error_locate(sd_ctx *ctx, const char *path, int line, int col, const char *where)
{
    char msg[SD__ERRMSG_MAX];
    sd_status st;
    if (!ctx) return SD_EINVAL;
    st = ctx->status;
    if (st == SD_OK || st == SD_ENOMEM || st == SD_EBUDGET || ctx->err_line) return st;
    memcpy(msg, ctx->errmsg, sizeof msg);
    ctx->status = SD_OK;
    return sd__error_at_path(ctx, st, path, line, col, "%s%s%s", msg, where ? " " : "",
                             where ? where : "");
}

void *sd__fail(sd_ctx *ctx, sd_status st, const char *fmt, ...)
{
    va_list ap;
    if (!ctx) return NULL;
    va_start(ap, fmt);
    set_error(ctx, st, 0, 0, fmt, ap);
    va_end(ap);
    return NULL;
}

/* The pool class of a block of size bytes, or -1 for a block that goes to
 * the allocator.  Class c holds blocks of pool_size(c) bytes, 8 less than a
 * multiple of 16: the sizes whose malloc chunks (a word of header, 16-byte
 * steps) have no slack, so that a pooled block takes no more memory than
 * malloc gave the request. */
static inline size_t pool_size(int c)
{
    if (c < SD__POOL_CLASSES) return (size_t)c * SD__POOL_STEP + 24;
    return (size_t)1024 << (c - SD__POOL_CLASSES);
}

/* Past the small classes, powers of two up to 64 KB for blocks that fill
 * one (to a sixteenth): the lowering's growing arrays and the normal
 * forms' chunks (poly.c) are allocated and freed by the thousand too, and
 * malloc's bins for them cost a twentieth of a small chain's derivation.
 * Blocks of other sizes go to malloc: rounded up and kept in the lists,
 * they held 22 MB more at the peak of the 32-joint tree. */
static inline int pool_class(const sd_ctx *ctx, size_t size)
{
    int c = SD__POOL_CLASSES;
    if (!ctx->pooled) return -1;
    if (size <= (size_t)SD__POOL_STEP * (SD__POOL_CLASSES - 1) + 24)
        return size <= 24 ? 0 : (int)((size - 9) / SD__POOL_STEP);
    while (c < SD__POOL_CLASSES + SD__POOL_BIG && pool_size(c) < size) c++;
    return c < SD__POOL_CLASSES + SD__POOL_BIG && size >= pool_size(c) - pool_size(c) / 16 ? c : -1;
}

static void pool_free(sd_ctx *ctx)
{
    int c;
    for (c = 0; c < SD__POOL_CLASSES + SD__POOL_BIG; c++) {
        void *p = ctx->pool[c];
        while (p) {
            void *next;
            memcpy(&next, p, sizeof next);
            ctx->alloc(ctx->ud, p, pool_size(c), 0);
            p = next;
        }
        ctx->pool[c] = NULL;
    }
    ctx->pool_bytes = 0;
}

/* Blocks up to 64 KB come from the pool's lists where they can: the
 * derivation and the lowering allocate and free short-lived blocks of a few
 * dozen bytes by the thousand (planar2.sdm: 21% of `symdyn c`'s instructions
 * in malloc and free).  A freed pooled block stays in its list until the
 * context is freed, up to SD__POOL_MAX_BYTES in all lists (glibc's free
 * lists merge neighbours for other sizes; lists without a bound held 60 MB
 * more at the peak of the 32-joint humanoid); other blocks go to malloc
 * and back. */
void *sd_ctx_alloc(sd_ctx *ctx, size_t size)
{
    void *p;
    int c;
    if (!ctx) return NULL;
    if (size == 0) size = 1;
    c = pool_class(ctx, size);
    if (c >= 0 && ctx->pool[c]) {
        p = ctx->pool[c];
        memcpy(&ctx->pool[c], p, sizeof p);
        ctx->pool_bytes -= pool_size(c);
        return p;
    }
    p = ctx->alloc(ctx->ud, NULL, 0, c >= 0 ? pool_size(c) : size);
    if (!p) sd__fail(ctx, SD_ENOMEM, NULL);
    return p;
}

void sd_ctx_dealloc(sd_ctx *ctx, void *ptr, size_t size)
{
    int c;
    if (!ctx || !ptr) return;
    check_size(ctx, ptr, size);
    c = pool_class(ctx, size);
    if (c >= 0 && ctx->pool_bytes + pool_size(c) <= SD__POOL_MAX_BYTES) {
        memcpy(ptr, &ctx->pool[c], sizeof ptr);
        ctx->pool[c] = ptr;
        ctx->pool_bytes += pool_size(c);
        return;
    }
    ctx->alloc(ctx->ud, ptr, c >= 0 ? pool_size(c) : size, 0);
}

/* A pooled block grows and shrinks in place where malloc can (a copy and a
 * free into the lists instead raised the 32-joint humanoid's peak by 9 MB:
 * the freed small blocks split the heap). */
void *sd_ctx_realloc(sd_ctx *ctx, void *ptr, size_t osize, size_t nsize)
{
    void *p;
    int oc, nc;
    if (!ctx) return NULL;
    if (nsize == 0) {
        sd_ctx_dealloc(ctx, ptr, osize);
        return NULL;
    }
    if (!ptr) return sd_ctx_alloc(ctx, nsize);
    check_size(ctx, ptr, osize);
    oc = pool_class(ctx, osize);
    nc = pool_class(ctx, nsize);
    if (oc >= 0 && oc == nc) return ptr; /* the block has room */
    p = ctx->alloc(ctx->ud, ptr, oc >= 0 ? pool_size(oc) : osize, nc >= 0 ? pool_size(nc) : nsize);
    if (!p) sd__fail(ctx, SD_ENOMEM, NULL);
    return p;
}

/* ------------------------------------------------------------------------ */
/* sd_buf                                                                    */

void sd_buf_init(sd_buf *b, sd_ctx *ctx)
{
    b->ctx = ctx;
    b->data = NULL;
    b->len = b->cap = 0;
    b->failed = 0;
}

void sd_buf_free(sd_buf *b)
{
    if (!b) return;
    if (b->data) sd_ctx_dealloc(b->ctx, b->data, b->cap);
    b->data = NULL;
    b->len = b->cap = 0;
}

/* Room for `extra` more bytes plus the terminating NUL. */
static int buf_reserve(sd_buf *b, size_t extra)
{
    size_t need, ncap;
    char *p;
    if (b->failed) return -1;
    if (extra > (size_t)-1 / 2 - b->len) goto fail;
    need = b->len + extra + 1;
    if (need <= b->cap) return 0;
    ncap = b->cap ? b->cap : 64;
    while (ncap < need) ncap *= 2;
    p = (char *)sd_ctx_realloc(b->ctx, b->data, b->cap, ncap);
    if (!p) goto fail;
    b->data = p;
    b->cap = ncap;
    return 0;
fail:
    b->failed = 1;
    if (b->ctx) sd__fail(b->ctx, SD_ENOMEM, NULL);
    return -1;
}

void sd_buf_putn(sd_buf *b, const char *s, size_t n)
{
    /* room already (b->failed leaves cap 0 or the last size): the common
     * case, sd__buf_add's; after buf_reserve there is room */
    if ((n >= b->cap - b->len || b->failed) && buf_reserve(b, n) != 0) return;
    if (n) sd__buf_add(b, s, n);
    else b->data[b->len] = '\0';
}

void sd_buf_puts(sd_buf *b, const char *s)
{
    sd_buf_putn(b, s, strlen(s));
}

static void put_unsigned(sd_buf *b, unsigned long long v, int neg)
{
    char tmp[24];
    size_t i = sizeof tmp;
    if (!neg && v < 1000 && !b->failed && b->cap - b->len > 4) {
        /* the generated code's indices and temporaries' numbers (t12, q[3]):
         * sd__buf_add's bytes without the copy */
        char *q = b->data + b->len;
        if (v >= 100) *q++ = (char)('0' + v / 100);
        if (v >= 10) *q++ = (char)('0' + v / 10 % 10);
        *q++ = (char)('0' + v % 10);
        *q = '\0';
        b->len = (size_t)(q - b->data);
        return;
    }
    do {
        tmp[--i] = (char)('0' + v % 10);
        v /= 10;
    } while (v);
    if (neg) tmp[--i] = '-';
    sd__buf_add(b, tmp + i, sizeof tmp - i);
}

void sd__buf_put_int(sd_buf *b, long long v)
{
    put_unsigned(b, v < 0 ? 0ULL - (unsigned long long)v : (unsigned long long)v, v < 0);
}

/* fmt as vsnprintf writes it where every conversion is %s, %c, %% or an
 * integer (%d %u, with l, ll or z; no flags, width or precision): the
 * generated code's statements are mostly names and integers, and glibc's
 * vsnprintf costs about 800 instructions a call, more than the header's
 * whole lowering of a small model.  Returns 0 at the first other
 * conversion, with what it wrote taken back. */
static int put_simple(sd_buf *b, const char *fmt, va_list ap)
{
    const char *s = fmt, *pc;
    size_t start = b->len;
    /* strchr: the header's long fixed texts (the banner, the sincos
     * kernel) are mostly runs without a conversion */
    while ((pc = strchr(s, '%')) != NULL) {
        char c;
        if (pc > s) sd__buf_add(b, s, (size_t)(pc - s));
        c = *++pc;
        if (c == '%') {
            sd_buf_putn(b, "%", 1);
        } else if (c == 's') {
            const char *a = va_arg(ap, const char *);
            sd_buf_puts(b, a ? a : "(null)"); /* as glibc writes it */
        } else if (c == 'c') {
            char ch = (char)va_arg(ap, int);
            sd_buf_putn(b, &ch, 1);
        } else if (c == 'd') {
            sd__buf_put_int(b, va_arg(ap, int));
        } else if (c == 'u') {
            put_unsigned(b, va_arg(ap, unsigned), 0);
        } else if (c == 'z' && (pc[1] == 'd' || pc[1] == 'u')) {
            if (*++pc == 'd') sd__buf_put_int(b, (long long)va_arg(ap, ptrdiff_t));
            else put_unsigned(b, va_arg(ap, size_t), 0);
        } else if (c == 'l' && pc[1] == 'l' && (pc[2] == 'd' || pc[2] == 'u')) {
            pc += 2;
            if (*pc == 'd') sd__buf_put_int(b, va_arg(ap, long long));
            else put_unsigned(b, va_arg(ap, unsigned long long), 0);
        } else if (c == 'l' && (pc[1] == 'd' || pc[1] == 'u')) {
            if (*++pc == 'd') sd__buf_put_int(b, va_arg(ap, long));
            else put_unsigned(b, va_arg(ap, unsigned long), 0);
        } else {
            if (!b->failed) {
                b->len = start;
                if (b->data) b->data[start] = '\0';
            }
            return 0;
        }
        s = pc + 1;
    }
    if (*s) sd_buf_puts(b, s);
    return 1;
}

void sd_buf_printf(sd_buf *b, const char *fmt, ...)
{
    va_list ap;
    char tmp[256];
    int n;
    if (b->failed) return;
    va_start(ap, fmt);
    n = put_simple(b, fmt, ap);
    va_end(ap);
    if (n) return;
    va_start(ap, fmt);
    n = vsnprintf(tmp, sizeof tmp, fmt, ap);
    va_end(ap);
    if (n < 0) return;
    if ((size_t)n < sizeof tmp) {
        sd_buf_putn(b, tmp, (size_t)n);
        return;
    }
    if (buf_reserve(b, (size_t)n) != 0) return;
    va_start(ap, fmt);
    vsnprintf(b->data + b->len, (size_t)n + 1, fmt, ap);
    va_end(ap);
    b->len += (size_t)n;
}

/* printf's decimal point follows LC_NUMERIC (and may be several bytes), so
 * every run of bytes that is not part of the C number syntax is rewritten to
 * one '.'.  Returns the length written to out (NUL-terminated, cap >= 2);
 * *has_point tells whether there is a '.' or an exponent. */
size_t sd__c_locale_number(const char *tmp, char *out, size_t cap, int *has_point)
{
    size_t i, o = 0;
    int in_junk = 0;
    *has_point = 0;
    for (i = 0; tmp[i] && o < cap - 1; i++) {
        char ch = tmp[i];
        if ((ch >= '0' && ch <= '9') || ch == '-' || ch == '+' || ch == 'e' || ch == 'E') {
            if (ch == 'e' || ch == 'E') *has_point = 1;
            out[o++] = ch;
            in_junk = 0;
        } else if (!in_junk) {
            out[o++] = '.';
            *has_point = 1;
            in_junk = 1;
        }
    }
    out[o] = '\0';
    return o;
}

/* The shortest "%.Ng" (N = 1 .. max) that reads back as v (as a float when
 * as_float): 0.0792, not 0.079200000000000007; 0.8f, not 0.80000001f. */
static int reads_back(char *tmp, size_t cap, int n, double v, int as_float)
{
    double r;
    snprintf(tmp, cap, "%.*g", n, v);
    r = strtod(tmp, NULL); /* the same locale as snprintf's */
    return as_float ? (float)r == (float)v : r == v;
}

/* The first NEAR_DIGITS significant digits of a double, correctly rounded
 * (one "%.40e"), from which the searches below round each candidate length
 * themselves instead of printing it again: the same value as "%.Ng" gives
 * wherever the digits past N are not exactly 5 0 0 ..., where a tie of the
 * rounded digits need not be one of v's (then that N is printed as
 * before).  A power of two tries up to 13 lengths one by one, a print and a
 * read each: 2^-51 in the sincos kernel was 1.5% of a small chain's
 * derivation and header. */
#define NEAR_DIGITS 41

typedef struct near_digits {
    char d[NEAR_DIGITS];
    int e10; /* the decimal exponent of d[0] */
    int neg, ok;
    /* half the gap from |v| to the next double up (the wider side), or 0
     * where v is not normal: a decimal twice as far as that from v reads
     * back as another double, which tells most lengths without strtod */
    double half_gap;
} near_digits;

static void near_digits_make(near_digits *nd, double v)
{
    char buf[80];
    const char *p = buf;
    int k = 0;
    nd->ok = 0;
    if (snprintf(buf, sizeof buf, "%.40e", v) >= (int)sizeof buf) return;
    nd->neg = *p == '-';
    if (nd->neg) p++;
    /* digits, the locale's radix between the first two, then the exponent */
    for (; *p && *p != 'e' && *p != 'E'; p++)
        if (*p >= '0' && *p <= '9') {
            if (k == NEAR_DIGITS) return;
            nd->d[k++] = *p;
        }
    if (k != NEAR_DIGITS || !*p || nd->d[0] == '0') return;
    nd->e10 = atoi(p + 1);
    nd->ok = 1;
    nd->half_gap = 0.0;
    if (fabs(v) >= 2.2250738585072014e-308 && fabs(v) <= 1e300) {
        int e2;
        frexp(v, &e2);
        nd->half_gap = ldexp(1.0, e2 - 54);
    }
}

/* 1 or 0: v's N-digit rounding from nd reads back as v; -1 where nd cannot
 * tell that rounding. */
static int near_reads_back(const near_digits *nd, int n, double v)
{
    char buf[NEAR_DIGITS + 16], *q = buf;
    int i, up, e = nd->e10 - (n - 1);
    char m[NEAR_DIGITS + 1];
    if (nd->d[n] != '5') {
        up = nd->d[n] > '5';
    } else {
        for (i = n + 1; i < NEAR_DIGITS && nd->d[i] == '0'; i++)
            ;
        if (i == NEAR_DIGITS) return -1;
        up = 1;
    }
    if (nd->half_gap > 0.0) {
        /* the distance from v in units of the last digit kept: the digits
         * dropped, or what rounding up adds (41 digits: v to 1e-40) */
        double t = 0.0;
        for (i = NEAR_DIGITS - 1; i >= n; i--) t = (t + (nd->d[i] - '0')) / 10.0;
        if (up) t = 1.0 - t;
        if (t * pow(10.0, e) > 2.0 * nd->half_gap) return 0;
    }
    memcpy(m + 1, nd->d, (size_t)n);
    m[0] = '0';
    if (up) {
        for (i = n; m[i] == '9'; i--) m[i] = '0';
        m[i]++;
    }
    if (nd->neg) *q++ = '-';
    /* the mantissa as an integer: no radix, which is the locale's */
    memcpy(q, m[0] == '0' ? m + 1 : m, (size_t)(m[0] == '0' ? n : n + 1));
    q += m[0] == '0' ? n : n + 1;
    snprintf(q, sizeof buf - (size_t)(q - buf), "e%d", e);
    return strtod(buf, NULL) == v;
}

/* reads_back of length n, by nd where it can tell; *in_tmp: the length
 * whose "%.Ng" tmp holds. */
static int try_length(char *tmp, size_t cap, int n, double v, int as_float, const near_digits *nd, int *in_tmp)
{
    if (!as_float && nd->ok) {
        int r = near_reads_back(nd, n, v);
        if (r >= 0) return r;
    }
    *in_tmp = n;
    return reads_back(tmp, cap, n, v, as_float);
}

static void shortest_g(char *tmp, size_t cap, double v, int as_float)
{
    int n, max = as_float ? 9 : 17, lo, hi, in_tmp; /* in_tmp: the N tmp holds */
    double m;
    int e;
    near_digits nd;
    for (n = 1; n < max && n <= 4; n++)
        if (reads_back(tmp, cap, n, v, as_float)) return;
    in_tmp = n - 1;
    nd.ok = 0;
    if (!as_float) near_digits_make(&nd, v);
    /* Past 4 digits (a computed constant: up to 17) by bisection, the same
     * N as the upward search: the N+1 digits nearest v are at most as far
     * from v as the N nearest (those are N+1 digits too), and a double whose
     * significand is not a power of two reads back from an interval
     * symmetric about it, both ends in or both out; so once N digits read
     * back, so do N+1.  A float's interval is about (float)v, not v, and a
     * power of two's is lopsided: those go on upwards. */
    m = frexp(v, &e);
    if (as_float || v != v || fabs(m) == 0.5 || m == 0.0 || fabs(v) > 1e308) {
        for (; n < max; n++)
            if (try_length(tmp, cap, n, v, as_float, &nd, &in_tmp)) break;
        if (in_tmp != n) snprintf(tmp, cap, "%.*g", n, v);
        return;
    }
    lo = n - 1; /* does not read back; max does */
    hi = max;
    /* a computed constant mostly needs 16 or 17: those two first */
    if (!try_length(tmp, cap, max - 2, v, 0, &nd, &in_tmp)) {
        hi = try_length(tmp, cap, max - 1, v, 0, &nd, &in_tmp) ? max - 1 : max;
        lo = hi - 1;
    } else {
        hi = max - 2;
    }
    while (hi - lo > 1) {
        int mid = lo + (hi - lo) / 2;
        if (try_length(tmp, cap, mid, v, 0, &nd, &in_tmp)) hi = mid;
        else lo = mid;
    }
    if (in_tmp != hi) snprintf(tmp, cap, "%.*g", hi, v);
}

static void put_shortest(sd_buf *b, double v, int as_float)
{
    char tmp[64], out[64];
    size_t o;
    int has_point;
    if (v != v) {
        sd_buf_puts(b, "nan");
        return;
    }
    if (v > 1.7976931348623157e308 || v < -1.7976931348623157e308) {
        sd_buf_puts(b, v > 0 ? "inf" : "-inf");
        return;
    }
    shortest_g(tmp, sizeof tmp, v, as_float);
    o = sd__c_locale_number(tmp, out, sizeof out - 2, &has_point);
    if (!has_point) {
        out[o++] = '.';
        out[o++] = '0';
    }
    sd_buf_putn(b, out, o);
}

void sd_buf_put_double(sd_buf *b, double v)
{
    put_shortest(b, v, 0);
}

void sd__buf_put_float(sd_buf *b, double v)
{
    put_shortest(b, v, 1);
}

char *sd__fmt_double(char out[SD__FMT_DOUBLE_MAX], double v, int digits)
{
    char tmp[SD__FMT_DOUBLE_MAX];
    int has_point;
    if (v != v) {
        memcpy(out, "nan", 4);
        return out;
    }
    if (v > 1.7976931348623157e308 || v < -1.7976931348623157e308) {
        memcpy(out, v > 0 ? "inf" : "-inf", v > 0 ? 4 : 5);
        return out;
    }
    if (digits == 0) {
        shortest_g(tmp, sizeof tmp, v, 0);
    } else {
        if (digits < 1) digits = 1;
        if (digits > 17) digits = 17;
        snprintf(tmp, sizeof tmp, "%.*g", digits, v);
    }
    sd__c_locale_number(tmp, out, SD__FMT_DOUBLE_MAX, &has_point);
    return out;
}

char *sd__fmt_fixed(char out[SD__FMT_DOUBLE_MAX], double v, int decimals)
{
    char tmp[512];
    int has_point;
    if (decimals < 0) decimals = 0;
    if (decimals > 40) decimals = 40;
    snprintf(tmp, sizeof tmp, "%.*f", decimals, v);
    sd__c_locale_number(tmp, out, SD__FMT_DOUBLE_MAX, &has_point);
    return out;
}
