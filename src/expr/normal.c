/*
 * src/expr/normal.c -- expressions into polys, the normal form, equality and
 * expansion (sd_expr_normal, sd_expr_normal_bounded, sd_expr_equal,
 * sd_expr_expand); the polys are those of poly.h.
 *
 * Normal-form rules (sd_expr_normal):
 *  - sin/cos/tan(u): u is normalised; every term k*m of u (m a monomial, k =
 *    p/q rational) becomes the angle atom m/q taken p times (|p| <= 32;
 *    larger multiples keep (k*m) as the angle), so sin(3x/2) is expanded in
 *    sin(x/2), cos(x/2) while sin(x/2) and sin(x) stay unrelated atoms.
 *    Integer multiples use the Chebyshev recurrences, sums the angle-sum
 *    identities.  An offset k*pi is exact where sin/cos are 0, +-1, +-1/2,
 *    +-3^(1/2)/2; other pi multiples are angle atoms.  A real offset gives
 *    real coefficients.  tan(u) = sin(u) * cos(u)^-1 (cos(u)^-1 a Laurent
 *    monomial when cos(u) is one term, else an opaque atom (normal cos(u))^-1).
 *  - products are distributed, positive integer powers expanded; other powers
 *    of sums are atoms of the normalised base with the exponent kept.
 *  - sin(A)^k, k integer >= 2, is rewritten with sin^2 = 1 - cos^2 while
 *    terms are formed, so sin exponents are in {0, 1} (negative allowed).
 *  - number bases: integer parts of exponents are folded into coefficients.
 */
#include "expr/poly.h"

/* ------------------------------------------------------------------------ */
/* Node -> poly                                                              */

static poly *poly_atom1(st *s, sd_expr *node, int kind)
{
    long a = sd__atom_get(s, node, kind);
    if (a < 0) return NULL;
    return sd__poly_mono(s, cf_int(1), (uint32_t)a, 1, 1);
}

/* A builder result r that stands for an opaque f(..): an atom if it is
 * still that kind of node, else (folded) its own normal form. */
static poly *opaque_or_poly(st *s, sd_expr *r, int kind_ok)
{
    if (!r) {
        s->failed = 1;
        return NULL;
    }
    if (kind_ok) return poly_atom1(s, r, A_PLAIN);
    return sd__to_poly(s, r);
}

/* cos(m A), sin(m A) for integer m != 0 via Chebyshev T and U. */
static int trig_multiple(st *s, uint32_t is, int64_t m, poly **pc, poly **ps)
{
    int64_t k = m < 0 ? -m : m, T[SIMP_MAX_MULT + 2][SIMP_MAX_MULT + 2], U[SIMP_MAX_MULT + 2][SIMP_MAX_MULT + 2];
    int64_t i, j;
    uint32_t ic = s->atoms[is].partner;
    poly *c, *sp;
    if (k == 1) {
        /* the recurrence's row 1, cos(A) and m sin(A), without its tables:
         * the same polys, made and filled as it does (the same work) */
        *pc = sd__poly_mono(s, cf_int(1), ic, 1, 1);
        *ps = *pc ? sd__poly_mono(s, cf_int(m), is, 1, 1) : NULL;
        return *ps != NULL;
    }
    /* rows 0..k are all the recurrence reads */
    memset(T, 0, (size_t)(k + 1) * sizeof(T[0]));
    memset(U, 0, (size_t)(k + 1) * sizeof(U[0]));
    T[0][0] = 1;
    T[1][1] = 1;
    U[0][0] = 1;
    U[1][1] = 2;
    for (i = 2; i <= k; i++) {
        for (j = 0; j <= i; j++) {
            T[i][j] = (j ? 2 * T[i - 1][j - 1] : 0) - T[i - 2][j];
            U[i][j] = (j ? 2 * U[i - 1][j - 1] : 0) - U[i - 2][j];
        }
    }
    c = sd__poly_new(s);
    sp = sd__poly_new(s);
    if (!c || !sp) return 0;
    for (j = 0; j <= k; j++) {
        fac f[2];
        size_t n = 0;
        if (T[k][j]) {
            if (j) {
                f[0].atom = ic;
                f[0].en = (int32_t)j;
                f[0].ed = 1;
                n = 1;
            }
            if (!sd__add_term(s, c, cf_int(T[k][j]), f, n)) return 0;
        }
        if (U[k - 1][j]) {
            fac g[2];
            fac a, b;
            a.atom = is;
            a.en = 1;
            a.ed = 1;
            b.atom = ic;
            b.en = (int32_t)j;
            b.ed = 1;
            n = 0;
            if (j == 0) {
                g[n++] = a;
            } else if (is < ic) {
                g[n++] = a;
                g[n++] = b;
            } else {
                g[n++] = b;
                g[n++] = a;
            }
            if (!sd__add_term(s, sp, cf_int(m < 0 ? -U[k - 1][j] : U[k - 1][j]), g, n)) return 0;
        }
    }
    sd__poly_finish(s, c);
    sd__poly_finish(s, sp);
    *pc = c;
    *ps = sp;
    return 1;
}

/* Exact cos/sin of (j/6)*pi, j in 0..11, as polys (3^(1/2) is a number atom). */
static int pi_sixths(st *s, int64_t j, poly **pc, poly **ps)
{
    /* value codes: 0, 1, -1, 1/2, -1/2, r = 3^(1/2)/2, -r */
    static const signed char cosv[12] = {1, 5, 3, 0, 4, 6, 2, 6, 4, 0, 3, 5};
    static const signed char sinv[12] = {0, 3, 5, 1, 5, 3, 0, 4, 6, 2, 6, 4};
    int w;
    for (w = 0; w < 2; w++) {
        int code = (w == 0 ? cosv : sinv)[j];
        poly *p;
        if (code <= 4) {
            static const int64_t nn[5] = {0, 1, -1, 1, -1}, dd[5] = {1, 1, 1, 2, 2};
            p = sd__poly_const(s, cf_make(nn[code], dd[code]));
        } else {
            sd_expr *three = sd_expr_int(s->ctx, 3);
            long a;
            if (!three) {
                s->failed = 1;
                return 0;
            }
            a = sd__atom_get(s, three, A_NUM);
            if (a < 0) return 0;
            p = sd__poly_mono(s, cf_make(code == 5 ? 1 : -1, 2), (uint32_t)a, 1, 2);
        }
        if (!p) return 0;
        if (w == 0) *pc = p;
        else *ps = p;
    }
    return 1;
}

/* sin / cos / tan of a normalised argument. */
/* sin and cos of the constant offset of the angle arg (its number and
 * k*pi terms) as polys in *C, *S; 0 on failure. */
static int trig_offset(st *s, const poly *arg, poly **C, poly **S)
{
    double roff = 0.0;
    int has_real = 0;
    cf kpi = cf_int(0);
    size_t i;
    for (i = 0; i < arg->nt; i++) {
        const term *t = &arg->t[i];
        const fac *f = arg->f + t->off;
        if (t->len == 1 && s->pi_atom >= 0 && f[0].atom == (uint32_t)s->pi_atom && f[0].en == 1 &&
            f[0].ed == 1) {
            if (t->c.real) {
                roff += t->c.r * 3.14159265358979323846;
                has_real = 1;
            } else {
                kpi = cf_add(kpi, t->c);
            }
        } else if (t->len == 0 && t->c.real) {
            roff += t->c.r;
            has_real = 1;
        }
    }
    if (has_real) {
        double v = roff + cf_dbl(kpi) * 3.14159265358979323846;
        *C = sd__poly_const(s, cf_realv(cos(v)));
        *S = sd__poly_const(s, cf_realv(sin(v)));
    } else if (kpi.real) {
        *C = sd__poly_const(s, cf_realv(cos(kpi.r * 3.14159265358979323846)));
        *S = sd__poly_const(s, cf_realv(sin(kpi.r * 3.14159265358979323846)));
    } else {
        /* k*pi, k = n/d: reduce mod 2 */
        int64_t n = kpi.n, d = kpi.d, r;
        int64_t twod;
        if (sd__mul_ovf(d, 2, &twod)) twod = 0;
        r = twod ? n % twod : 0;
        if (r < 0) r += twod;
        if (twod && 6 % d == 0) {
            if (!pi_sixths(s, r * (6 / d), C, S)) return 0;
        } else {
            sd_expr *ang = sd_expr_mul(s->ctx, sd_expr_rational(s->ctx, twod ? r : n, d), s->ctx->pi);
            long is;
            if (!ang) {
                s->failed = 1;
                return 0;
            }
            is = sd__trig_pair(s, ang);
            if (is == -2) return 0;
            if (is >= 0) {
                *C = poly_atom1(s, s->atoms[s->atoms[is].partner].node, A_COS);
                *S = poly_atom1(s, s->atoms[is].node, A_SIN);
            } else {
                *C = sd__to_poly(s, sd_expr_cos(s->ctx, ang));
                *S = sd__to_poly(s, sd_expr_sin(s->ctx, ang));
            }
        }
    }
    return *C && *S;
}

/* tan = sin * cos^-1 of the polys S and C of one angle. */
static poly *tan_poly(st *s, poly *S, poly *C)
{
    if (C->nt == 0) {
        s->failed = 1;
        sd__fail(s->ctx, SD_EDOMAIN, "tan: cos of the argument is zero");
        return NULL;
    }
    if (C->nt == 1) {
        const term *t = &C->t[0];
        poly *inv = sd__poly_new(s);
        size_t j;
        if (!inv) return NULL;
        GROWN(s, s->tmp1, s->ctmp1, t->len + 1);
        for (j = 0; j < t->len; j++) {
            s->tmp1[j] = C->f[t->off + j];
            s->tmp1[j].en = -s->tmp1[j].en;
        }
        if (!sd__add_term(s, inv, cf_inv(t->c), s->tmp1, t->len)) return NULL;
        sd__poly_finish(s, inv);
        return sd__poly_mul(s, S, inv);
    }
    {
        sd_expr *cn = sd__poly_node(s, C);
        long a;
        if (!cn) {
            s->failed = 1;
            return NULL;
        }
        a = sd__atom_get(s, cn, A_PLAIN);
        if (a < 0) return NULL;
        return sd__poly_mul(s, S, sd__poly_mono(s, cf_int(1), (uint32_t)a, -1, 1));
    }
}

static inline int swelled_before(st *s, sd_expr *e, int angle);
static void note_swell(st *s, sd_expr *e, int angle);

/* sin / cos / tan of the normalised angle arg. */
static poly *trig_poly_of(st *s, sd_fn fn, poly *arg)
{
    poly *C = NULL, *S = NULL;
    size_t i;
    if (!trig_offset(s, arg, &C, &S)) return NULL;
    /* then every non-offset term as (angle atom, integer multiple) */
    for (i = 0; i < arg->nt && st_ok(s); i++) {
        const term *t = &arg->t[i];
        const fac *f = arg->f + t->off;
        sd_expr *ang;
        int64_t mult = 1;
        long is;
        poly *Cm, *Sm, *C2, *S2;
        if (t->len == 1 && s->pi_atom >= 0 && f[0].atom == (uint32_t)s->pi_atom && f[0].en == 1 &&
            f[0].ed == 1)
            continue;
        if (t->len == 0 && t->c.real) continue;
        if (t->c.real) {
            ang = sd__mono_node(s, t->c, f, t->len);
        } else {
            int64_t p = t->c.n;
            if (p > SIMP_MAX_MULT || p < -SIMP_MAX_MULT) {
                mult = p < 0 ? -1 : 1;
                ang = sd__mono_node(s, cf_make(p < 0 ? -p : p, t->c.d), f, t->len);
            } else {
                mult = p;
                ang = sd__mono_node(s, cf_make(1, t->c.d), f, t->len);
            }
        }
        if (!ang) {
            s->failed = 1;
            return NULL;
        }
        is = sd__trig_pair(s, ang);
        if (is == -2) return NULL;
        if (is < 0) {
            /* sin/cos of this angle fold to something else: use those values */
            poly *c1 = sd__to_poly(s, sd_expr_cos(s->ctx, sd_expr_scale(s->ctx, sd_expr_int(s->ctx, mult), ang)));
            poly *s1 = sd__to_poly(s, sd_expr_sin(s->ctx, sd_expr_scale(s->ctx, sd_expr_int(s->ctx, mult), ang)));
            Cm = c1;
            Sm = s1;
            if (!Cm || !Sm) return NULL;
        } else if (!trig_multiple(s, (uint32_t)is, mult, &Cm, &Sm)) {
            return NULL;
        } else if (!s->max_work && C->nt == 1 && C->t[0].len == 0 && cf_is_one(C->t[0].c) && S->nt == 0) {
            /* no offset: cos = 1 Cm - 0 Sm and sin = 0 Cm + 1 Sm are Cm and
             * Sm term for term (fresh, reduced polys), the angle of most
             * trig atoms; only their work would differ, which nothing
             * reads without a work bound */
            C = Cm;
            S = Sm;
            continue;
        }
        C2 = sd__poly_mul2(s, C, Cm, cf_int(-1), S, Sm);
        S2 = sd__poly_mul2(s, S, Cm, cf_int(1), C, Sm);
        if (!C2 || !S2) return NULL;
        C = C2;
        S = S2;
    }
    if (!st_ok(s)) return NULL;
    if (fn == SD_FN_SIN) return S;
    if (fn == SD_FN_COS) return C;
    return tan_poly(s, S, C);
}

/* sin, cos and tan of one angle compute the same sin and cos of it, so
 * where one of them swelled the others do (see "Swelled normal forms"). */
static poly *trig_poly(st *s, sd_expr *e)
{
    poly *r = NULL, *arg = sd__to_poly(s, e->u.v.a[0]);
    if (!arg || swelled_before(s, e->u.v.a[0], 1)) return NULL;
    r = trig_poly_of(s, (sd_fn)e->fn, arg);
    if (!r) note_swell(s, e->u.v.a[0], 1);
    return r;
}

/* base ^ (n/d) for a non-positive-integer exponent */
static poly *pow_poly(st *s, sd_expr *base, int64_t n, int64_t d)
{
    poly *b = sd__to_poly(s, base);
    if (!b) return NULL;
    if (n > INT32_MAX || n < -INT32_MAX || d > INT32_MAX) {
        return opaque_or_poly(s, sd_expr_pow(s->ctx, sd__poly_node(s, b), sd_expr_rational(s->ctx, n, d)), 1);
    }
    if (b->nt == 0) {
        s->failed = 1;
        sd__fail(s->ctx, SD_EDOMAIN, "normal form: 0 to a negative power");
        return NULL;
    }
    if (b->nt == 1 && b->t[0].len == 0) {
        /* a numeric base */
        cf c = b->t[0].c;
        if (d == 1) return sd__poly_const(s, cf_powi(c, n));
        if (c.real) {
            if (c.r > 0) return sd__poly_const(s, cf_realv(pow(c.r, (double)n / (double)d)));
        } else if (c.n > 0 && c.d == 1) {
            long a = sd__atom_get(s, sd_expr_int(s->ctx, c.n), A_NUM);
            if (a < 0) return NULL;
            return sd__poly_mono(s, cf_int(1), (uint32_t)a, (int32_t)n, (int32_t)d);
        }
    } else if (b->nt == 1 && (d == 1 || (cf_is_one(b->t[0].c) && b->t[0].len == 1 &&
                                         b->f[b->t[0].off].en == 1 && b->f[b->t[0].off].ed == 1))) {
        /* a monomial to an integer power, or an atom to any power */
        const term *t = &b->t[0];
        poly *p = sd__poly_new(s);
        size_t j;
        if (!p) return NULL;
        GROWN(s, s->tmp1, s->ctmp1, t->len + 1);
        for (j = 0; j < t->len; j++) {
            int64_t en = (int64_t)b->f[t->off + j].en * n, ed = (int64_t)b->f[t->off + j].ed * d,
                    g = sd__gcd64(en, ed);
            en /= g;
            ed /= g;
            if (en > INT32_MAX || en < -INT32_MAX || ed > INT32_MAX) {
                sd__fail(s->ctx, SD_EOVERFLOW, "normal form: exponent overflow");
                s->failed = 1;
                return NULL;
            }
            s->tmp1[j].atom = b->f[t->off + j].atom;
            s->tmp1[j].en = (int32_t)en;
            s->tmp1[j].ed = (int32_t)ed;
        }
        if (!sd__add_term(s, p, d == 1 ? cf_powi(t->c, n) : cf_int(1), s->tmp1, t->len)) return NULL;
        sd__poly_finish(s, p);
        return p;
    }
    {
        /* opaque: the normalised base as an atom, the exponent kept */
        sd_expr *bn = sd__poly_node(s, b);
        long a;
        if (!bn) {
            s->failed = 1;
            return NULL;
        }
        a = sd__atom_get(s, bn, A_PLAIN);
        if (a < 0) return NULL;
        return sd__poly_mono(s, cf_int(1), (uint32_t)a, (int32_t)n, (int32_t)d);
    }
}

/* Expanding (a sum of nt terms)^k: the result can have C(k + nt - 1, nt - 1)
 * terms (all monomials of degree k in nt unknowns), and the time grows with
 * their square.  A fuzzed model file had (0.003 + ...)^5000050: five million
 * multiplications (28 s), m*(q + 1)^20000 took minutes, and (a + b)^2805
 * 1.8 s by squaring (its last products have 10^6 term pairs).  Squares are
 * always expanded (|v|^2 of the kinetic energy, whose sums are big on a
 * 7-joint arm); higher powers only while the bound stays below
 * POW_EXPAND_MAX_TERMS (and max_terms of a bounded normal form), else the
 * sum stays an atom to the power k: still a canonical form, only less
 * expanded. */
#define POW_EXPAND_MAX_TERMS 1000.0
/* up to this exponent, multiply k times (the order of the roundings of real
 * coefficients stays what it always was); beyond, square and multiply */
#define POW_SEQUENTIAL_MAX 64

static int expansion_fits(const st *s, size_t nt, int64_t k)
{
    double limit = s->max_terms && (double)s->max_terms < POW_EXPAND_MAX_TERMS
                       ? (double)s->max_terms
                       : POW_EXPAND_MAX_TERMS,
           terms = 1.0;
    size_t i;
    if (k <= 2) return 1;
    for (i = 1; i < nt; i++) {
        terms *= (double)(k + (int64_t)i) / (double)i;
        if (terms > limit) return 0;
    }
    return 1;
}

static poly *poly_powi(st *s, const poly *f, int64_t k)
{
    poly *r = sd__poly_const(s, cf_int(1));
    const poly *sq = f;
    while (k > 0 && r && sq && st_ok(s)) {
        if (k & 1) r = sd__poly_mul(s, r, sq);
        k >>= 1;
        if (k) sq = sd__poly_mul(s, sq, sq);
    }
    return st_ok(s) ? r : NULL;
}

/* p * f, p this conversion's own product so far: in place where both are
 * one term (sd__poly_mul_mono). */
static poly *mul_into(st *s, poly *p, const poly *f)
{
    int r;
    if (!p || !f) return NULL;
    r = sd__poly_mul_mono(s, p, f);
    return r > 0 ? p : r < 0 ? NULL : sd__poly_mul(s, p, f);
}

#define ATOMS_MUL_MAX 16

/* The poly of the product e (a MUL) where every factor converts to one atom
 * to the power 1 (coefficient 1) and every exponent is a number: the
 * monomials of normal forms, converted again wherever a larger form
 * contains one.  It is the term that the general conversion below makes
 * with a poly for the coefficient and one multiplication in place per
 * factor (sd__poly_mul_mono): the same factors converted in the same order,
 * the same merges of exponents (sd__mono_mul) and the same coefficient
 * (each factor's is exactly 1); where a merge or a power would need one of
 * sd__add_term's reductions it gives up (0) before anything but the
 * factors' own conversions, which the general path then finds memoised;
 * 1 when *out is the poly, or NULL where that path fails as well.  Not
 * under a work bound, whose charges differ. */
static int atoms_mul_poly(st *s, sd_expr *e, poly **out)
{
    fac acc[2][ATOMS_MUL_MAX];
    size_t i, len = 0;
    int cur = 0;
    poly *p;
    cf c;
    *out = NULL;
    if (s->max_work || e->n > ATOMS_MUL_MAX) return 0;
    for (i = 0; i < e->n; i++) {
        sd_expr *x = e->u.v.c[i];
        const poly *f;
        const fac *g;
        fac h;
        long k;
        size_t j;
        if (x->kind != SD_NUM || x->u.q.num > INT32_MAX || x->u.q.num < -INT32_MAX || x->u.q.den > INT32_MAX)
            return 0;
        /* NULL: the general path's conversion of this factor fails too */
        f = sd__to_poly(s, e->u.v.a[i]);
        if (!f) return 1;
        if (f->nt != 1 || f->raw || f->t[0].len != 1 || !cf_is_one(f->t[0].c)) return 0;
        g = f->f + f->t[0].off;
        if (g->en != 1 || g->ed != 1 || s->atoms[g->atom].kind == A_NUM) return 0;
        h.atom = g->atom;
        h.en = (int32_t)x->u.q.num;
        h.ed = (int32_t)x->u.q.den;
        if (s->mode == MODE_NORMAL && s->atoms[h.atom].kind == A_SIN && h.ed == 1 && h.en >= 2) return 0;
        k = sd__mono_mul(s, acc[cur], len, &h, 1, acc[!cur]);
        if (k < 0) return 1;
        cur = !cur;
        len = (size_t)k;
        for (j = 0; j < len; j++) {
            int kind = s->atoms[acc[cur][j].atom].kind;
            if (kind == A_NUM && (acc[cur][j].en >= acc[cur][j].ed || acc[cur][j].en < 0)) return 0;
            if (s->mode == MODE_NORMAL && kind == A_SIN && acc[cur][j].ed == 1 && acc[cur][j].en >= 2)
                return 0;
        }
    }
    if (!st_ok(s)) return 1;
    c = cf_of_number(e->u.v.coef);
    p = sd__poly_new(s);
    if (!p || !sd__add_term(s, p, c, acc[cur], len)) return 1;
    sd__poly_finish(s, p);
    *out = p;
    return 1;
}

static poly *to_poly_raw(st *s, sd_expr *e)
{
    size_t i;
    switch ((sd_kind)e->kind) {
    case SD_NUM:
        return sd__poly_const(s, cf_make(e->u.q.num, e->u.q.den));
    case SD_REAL:
        return sd__poly_const(s, cf_realv(e->u.r));
    case SD_CONST: {
        poly *p = poly_atom1(s, e, A_PLAIN);
        if (p && e == s->ctx->pi) s->pi_atom = (int)sd__atom_get(s, e, A_PLAIN);
        return p;
    }
    case SD_SYM:
        return poly_atom1(s, e, A_PLAIN);
    case SD_FUNC: {
        sd_fn fn = (sd_fn)e->fn;
        poly *a;
        sd_expr *an, *r;
        if (s->mode == MODE_NORMAL && (fn == SD_FN_SIN || fn == SD_FN_COS || fn == SD_FN_TAN))
            return trig_poly(s, e);
        a = sd__to_poly(s, e->u.v.a[0]);
        an = sd__poly_node(s, a);
        if (!an) {
            s->failed = 1;
            return NULL;
        }
        r = sd_expr_func(s->ctx, fn, an);
        return opaque_or_poly(s, r, r && r->kind == SD_FUNC && r->fn == fn && r->u.v.a[0] == an);
    }
    case SD_POW: {
        poly *b = sd__to_poly(s, e->u.v.a[0]), *x = sd__to_poly(s, e->u.v.a[1]);
        sd_expr *bn = sd__poly_node(s, b), *xn = sd__poly_node(s, x), *r;
        if (!bn || !xn) {
            s->failed = 1;
            return NULL;
        }
        r = sd_expr_pow(s->ctx, bn, xn);
        return opaque_or_poly(s, r, r && r->kind == SD_POW);
    }
    case SD_MUL: {
        poly *p;
        if (atoms_mul_poly(s, e, &p)) return p;
        p = sd__poly_const(s, cf_of_number(e->u.v.coef));
        for (i = 0; i < e->n && p; i++) {
            sd_expr *x = e->u.v.c[i], *b = e->u.v.a[i];
            poly *f;
            if (x->kind == SD_NUM && x->u.q.den == 1 && x->u.q.num > 0) {
                int64_t k;
                f = sd__to_poly(s, b);
                if (!f) return NULL;
                if (f->nt == 1 && x->u.q.num == 1 && !f->raw) {
                    /* a monomial to the power 1: its own poly, not
                     * pow_poly's copy (the same term), most factors of a
                     * product; the copy's two units of work (a poly made,
                     * a term inserted) are charged as before, so bounded
                     * forms give up where they did */
                    int copy_charged = st_work(s) && st_work(s);
                    p = mul_into(s, p, copy_charged ? f : NULL);
                } else if (f->nt == 1 || !expansion_fits(s, f->nt, x->u.q.num)) {
                    /* a monomial's power, or a sum kept as atom^k */
                    f = pow_poly(s, b, x->u.q.num, 1);
                    p = mul_into(s, p, f);
                } else if (x->u.q.num > POW_SEQUENTIAL_MAX) {
                    p = sd__poly_mul(s, p, poly_powi(s, f, x->u.q.num));
                } else {
                    for (k = 0; k < x->u.q.num && p; k++) p = sd__poly_mul(s, p, f);
                }
                continue;
            }
            if (x->kind == SD_NUM) {
                f = pow_poly(s, b, x->u.q.num, x->u.q.den);
            } else {
                poly *bp = sd__to_poly(s, b);
                sd_expr *bn = sd__poly_node(s, bp), *r;
                if (!bn) {
                    s->failed = 1;
                    return NULL;
                }
                r = sd_expr_pow(s->ctx, bn, x);
                f = opaque_or_poly(s, r, r != NULL);
            }
            p = mul_into(s, p, f);
        }
        return p;
    }
    case SD_ADD: {
        poly *p = sd__poly_new(s);
        if (!p) return NULL;
        if (!sd__add_term(s, p, cf_of_number(e->u.v.coef), NULL, 0))
            return NULL;
        for (i = 0; i < e->n; i++) {
            poly *t = sd__to_poly(s, e->u.v.a[i]);
            sd_expr *k = e->u.v.c[i];
            if (!t) return NULL;
            if (!sd__poly_addto(s, p, t, cf_of_number(k)))
                return NULL;
        }
        sd__poly_finish(s, p);
        return p;
    }
    }
    s->failed = 1;
    sd__fail(s->ctx, SD_EINVAL, "normal form: unknown node kind");
    return NULL;
}

/* ---- Swelled normal forms ----
 *
 * A normal form bounded to b terms is abandoned as soon as one polynomial
 * of its computation has more than b terms, and the expression is kept as
 * it is.  Deep chains abandon most of their frame entries (cos of a sum of
 * 8 angles already has 128 terms), and every enclosing entry repeated that
 * work before giving up in the same place: 64% of the derivation time of a
 * 20-link chain.  So the context remembers (e, b) where e's computation
 * swelled, and a later computation at bound b that meets e gives up at
 * once: it would convert e in full (every operand is converted before
 * anything else) and swell in the same place.
 *
 * One thing changes how e converts: a subexpression whose normal form was
 * memoised in the meantime is converted from that form, which may swell
 * less.  A normal form memoised with a bound <= b changes nothing (its own
 * computation stayed within b), so a record is valid only while no normal
 * form with a larger bound (or none) has been memoised since: its stamp is
 * the count of those (puts_above).  Calls bounded by work (sd__normal_work)
 * neither record nor use the memo: their work charge is part of their
 * result.  The results are those of computing everything (test_normal_memo). */

static size_t puts_above(const sd_ctx *ctx, size_t bound)
{
    size_t i, n = ctx->normal_puts_other;
    for (i = 0; i < ctx->nnormal_puts; i++)
        if (ctx->normal_puts[i].bound == 0 || ctx->normal_puts[i].bound > bound) n += ctx->normal_puts[i].puts;
    return n;
}

static void count_put(sd_ctx *ctx, size_t bound)
{
    size_t i;
    for (i = 0; i < ctx->nnormal_puts; i++)
        if (ctx->normal_puts[i].bound == bound) {
            ctx->normal_puts[i].puts++;
            return;
        }
    if (i == SD__NORMAL_BOUNDS) {
        /* counted as above every bound: records only expire sooner */
        ctx->normal_puts_other++;
        return;
    }
    ctx->normal_puts[i].bound = bound;
    ctx->normal_puts[i].puts = 1;
    ctx->nnormal_puts++;
}

static int swell_memo_applies(const st *s)
{
    return s->max_terms && !s->max_work && !s->ctx->normal_share_off;
}

/* The memo's second key: the bound, and whether e is the angle of a
 * sin/cos/tan rather than the expression itself. */
static void *swell_key(const st *s, int angle)
{
    return (void *)(uintptr_t)(2 * s->max_terms + (size_t)angle);
}

static int swelled_record(st *s, sd_expr *e, int angle)
{
    void *v;
    if (!swell_memo_applies(s)) return 0;
    v = sd__memo_get(&s->ctx->swell_memo, e, swell_key(s, angle));
    if (v && (size_t)((uintptr_t)v - 1) == puts_above(s->ctx, s->max_terms)) {
        s->abandoned = s->swelled = 1;
        return 1;
    }
    return 0;
}

/* Inline where nothing has swelled yet (most derivations): every
 * conversion asks. */
static inline int swelled_before(st *s, sd_expr *e, int angle)
{
    return s->ctx->swell_memo.count && swelled_record(s, e, angle);
}

/* After a computation of s that failed: records that e swelled, if it did
 * (s was whole when e's computation began). */
static void note_swell(st *s, sd_expr *e, int angle)
{
    if (s->swelled && !s->failed && swell_memo_applies(s) &&
        sd__memo_put(s->ctx, &s->ctx->swell_memo, e, swell_key(s, angle),
                     (void *)(uintptr_t)(puts_above(s->ctx, s->max_terms) + 1)) != 0)
        s->failed = 1;
}

poly *sd__to_poly(st *s, sd_expr *e)
{
    poly *p;
    sd_expr *pre = e;
    if (!e) {
        s->failed = 1;
        return NULL;
    }
    if (!st_ok(s)) return NULL;
    p = sd__memo_get(&s->pmemo, e, NULL);
    if (p) return p;
    if (s->depth >= SIMP_MAX_DEPTH) {
        s->failed = 1;
        sd__fail(s->ctx, SD_EINVAL, "normal form: expression nested too deeply");
        return NULL;
    }
    if (s->mode == MODE_NORMAL && swelled_before(s, e, 0)) return NULL;
    s->depth++;
    if (s->mode == MODE_NORMAL && !(e->flags & SD_F_NORMAL)) {
        sd_expr *n = sd__memo_get(&s->ctx->normal_memo, e, NULL);
        if (n && n != e) pre = n;
    }
    p = pre != e ? sd__to_poly(s, pre) : to_poly_raw(s, e);
    s->depth--;
    if (!p) {
        if (s->mode == MODE_NORMAL) note_swell(s, e, 0);
        return NULL;
    }
    if (sd__memo_put(s->ctx, &s->pmemo, e, NULL, p) != 0) {
        s->failed = 1;
        return NULL;
    }
    return p;
}

/* ------------------------------------------------------------------------ */
/* State setup and the public entry points                                   */

void sd__st_init(st *s, sd_ctx *ctx, int mode, size_t max_terms)
{
    memset(s, 0, sizeof(*s));
    s->ctx = ctx;
    s->mode = mode;
    s->max_terms = max_terms;
    s->pi_atom = -1;
    sd__memo_init(&s->atom_memo);
    sd__memo_init(&s->angle_memo);
    sd__memo_init(&s->pmemo);
}

void sd__st_free(st *s)
{
    sd__poly_mem_free(s);
    sd_ctx_dealloc(s->ctx, s->atoms, s->catoms * sizeof(atom));
    sd_ctx_dealloc(s->ctx, s->tmp1, s->ctmp1 * sizeof(fac));
    sd_ctx_dealloc(s->ctx, s->tmp2, s->ctmp2 * sizeof(fac));
    sd_ctx_dealloc(s->ctx, s->tmp3, s->ctmp3 * sizeof(fac));
    sd_ctx_dealloc(s->ctx, s->tmp4, s->ctmp4 * sizeof(fac));
    sd__memo_free(s->ctx, &s->atom_memo);
    sd__memo_free(s->ctx, &s->angle_memo);
    sd__memo_free(s->ctx, &s->pmemo);
}

/* pi must be known as the pi atom before any argument is analysed, since
 * "x + pi" may be met before a bare pi. */
void sd__st_prime_pi(st *s)
{
    if (s->ctx->pi) {
        long a = sd__atom_get(s, s->ctx->pi, A_PLAIN);
        if (a >= 0) s->pi_atom = (int)a;
    }
}

/* work: NULL for no bound, else the work left, reduced by what is used. */
static sd_expr *normal_impl(sd_ctx *ctx, sd_expr *e, size_t max_terms, size_t *work)
{
    st s;
    poly *p;
    sd_expr *r = NULL, *m;
    if (!e || sd_ctx_status(ctx) != SD_OK) return NULL;
    if (e->flags & SD_F_NORMAL) return e;
    m = sd__memo_get(&ctx->normal_memo, e, NULL);
    if (m) return m;
    if (work && *work == 0) return e;
    sd__st_init(&s, ctx, MODE_NORMAL, max_terms);
    s.max_work = work ? *work : 0;
    sd__st_prime_pi(&s);
    p = sd__to_poly(&s, e);
    if (p && st_ok(&s)) r = sd__poly_node(&s, p);
    st_charge(&s, work);
    if (s.abandoned && !s.failed && sd_ctx_status(ctx) == SD_OK) {
        sd__st_free(&s);
        return e;
    }
    sd__st_free(&s);
    if (!r || sd_ctx_status(ctx) != SD_OK) {
        if (sd_ctx_status(ctx) == SD_OK) sd__fail(ctx, SD_ENOMEM, "normal form: out of memory");
        return NULL;
    }
    r->flags |= SD_F_NORMAL;
    if (sd__memo_put(ctx, &ctx->normal_memo, e, NULL, r) != 0) return NULL;
    count_put(ctx, max_terms);
    return r;
}

/* The bounded normal forms of in[0..count) into out, computed in one state
 * so that the polys of the subexpressions the entries share are made once.
 * The results are those of sd_expr_normal_bounded entry by entry: an entry
 * that swells leaves only complete polys behind, and an entry's own poly is
 * forgotten once its normal form is memoised, since a later entry that
 * contains it converts that normal form, as it would in a call of its own. */
sd_status sd__normal_bounded_n(sd_ctx *ctx, size_t count, sd_expr *const *in, sd_expr **out,
                               size_t max_terms)
{
    st s;
    size_t i;
    if (sd_ctx_status(ctx) != SD_OK) return sd_ctx_status(ctx);
    if (ctx->normal_share_off) {
        for (i = 0; i < count; i++)
            if (!(out[i] = normal_impl(ctx, in[i], max_terms, NULL))) {
                if (sd_ctx_status(ctx) == SD_OK) sd__fail(ctx, SD_EINVAL, "normal form: no expression");
                return sd_ctx_status(ctx);
            }
        return SD_OK;
    }
    sd__st_init(&s, ctx, MODE_NORMAL, max_terms);
    sd__st_prime_pi(&s);
    for (i = 0; i < count && !s.failed; i++) {
        sd_expr *e = in[i], *r = NULL, *m;
        poly *p;
        out[i] = e;
        if (!e) {
            sd__fail(ctx, SD_EINVAL, "normal form: no expression");
            break;
        }
        if (e->flags & SD_F_NORMAL) continue;
        m = sd__memo_get(&ctx->normal_memo, e, NULL);
        if (m) {
            out[i] = m;
            continue;
        }
        s.abandoned = s.swelled = 0;
        p = sd__to_poly(&s, e);
        if (!p || !st_ok(&s)) {
            if (s.abandoned && !s.failed && sd_ctx_status(ctx) == SD_OK) continue;
            break;
        }
        r = sd__poly_node(&s, p);
        if (!r || sd_ctx_status(ctx) != SD_OK) break;
        r->flags |= SD_F_NORMAL;
        if (sd__memo_put(ctx, &ctx->normal_memo, e, NULL, r) != 0 ||
            sd__memo_put(ctx, &s.pmemo, e, NULL, NULL) != 0)
            break;
        count_put(ctx, max_terms);
        out[i] = r;
    }
    sd__st_free(&s);
    if (i < count && sd_ctx_status(ctx) == SD_OK) sd__fail(ctx, SD_ENOMEM, "normal form: out of memory");
    return sd_ctx_status(ctx);
}

sd_expr *sd_expr_normal(sd_ctx *ctx, sd_expr *e)
{
    return normal_impl(ctx, e, 0, NULL);
}

sd_expr *sd_expr_normal_bounded(sd_ctx *ctx, sd_expr *e, size_t max_terms)
{
    return normal_impl(ctx, e, max_terms, NULL);
}

sd_expr *sd__normal_work(sd_ctx *ctx, sd_expr *e, size_t max_terms, size_t *work)
{
    return normal_impl(ctx, e, max_terms, work);
}

int sd__is_normal(const sd_expr *e) { return e && (e->flags & SD_F_NORMAL); }

int sd__normal_shared(const sd_ctx *ctx) { return !ctx->normal_share_off; }

int sd_expr_equal(sd_ctx *ctx, sd_expr *a, sd_expr *b)
{
    sd_expr *d, *n;
    if (!a || !b || sd_ctx_status(ctx) != SD_OK) return -1;
    if (a == b) return 1;
    d = sd_expr_sub(ctx, a, b);
    n = sd_expr_normal(ctx, d);
    if (!n) return -1;
    return sd_expr_is_zero(n) ? 1 : 0;
}

sd_expr *sd_expr_expand(sd_ctx *ctx, sd_expr *e)
{
    st s;
    poly *p;
    sd_expr *r = NULL;
    if (!e || sd_ctx_status(ctx) != SD_OK) return NULL;
    if (e->flags & SD_F_EXPANDED) return e;
    sd__st_init(&s, ctx, MODE_EXPAND, 0);
    p = sd__to_poly(&s, e);
    if (p && st_ok(&s)) r = sd__poly_node(&s, p);
    sd__st_free(&s);
    if (!r || sd_ctx_status(ctx) != SD_OK) {
        if (sd_ctx_status(ctx) == SD_OK) sd__fail(ctx, SD_ENOMEM, "expand: out of memory");
        return NULL;
    }
    r->flags |= SD_F_EXPANDED;
    return r;
}

