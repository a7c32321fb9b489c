/*
 * src/expr/compact.c -- the compact printing form (sd_expr_compact): the
 * normal form regrouped as Fourier terms (fourier.c), collected by the
 * state, factored, and put in the shapes a textbook prints (poly.h).
 */
#include "expr/poly.h"
#include "expr/workform.h"

static size_t key_state(st *s, const poly *p, size_t i, void *ud)
{
    const term *t = &p->t[i];
    const unsigned char *isst = ud;
    size_t j, n = 0;
    if (s->ctmp4 < t->len + 1) {
        void *q = st_grow(s, s->tmp4, &s->ctmp4, t->len + 1, sizeof(fac));
        if (!q) return 0;
        s->tmp4 = q;
    }
    for (j = 0; j < t->len; j++)
        if (isst && isst[p->f[t->off + j].atom]) s->tmp4[n++] = p->f[t->off + j];
    return n;
}

static size_t text_len(sd_ctx *ctx, const sd_expr *e);

static int exp_lt(int32_t an, int32_t ad, int32_t bn, int32_t bd)
{
    return (int64_t)an * bd < (int64_t)bn * ad;
}

/* Greedy factoring of a sum of terms (a built poly of the expand-mode state). */
/* The rational content of Q (gcd of the numerators over the lcm of the
 * denominators, negative when every coefficient is), or -1 / 1 for real
 * coefficients. */
static cf poly_content(const poly *Q)
{
    size_t i;
    cf content = cf_int(1);
    int exact = 1, allneg = 1;
    for (i = 0; i < Q->nt; i++) {
        if (Q->t[i].c.real) exact = 0;
        if (cf_dbl(Q->t[i].c) > 0) allneg = 0;
    }
    if (exact) {
        int64_t g = 0, l = 1;
        for (i = 0; i < Q->nt && exact; i++) {
            int64_t d = Q->t[i].c.d, gg = sd__gcd64(l, d), nl;
            g = sd__gcd64(g, Q->t[i].c.n);
            if (sd__mul_ovf(l / gg, d, &nl)) exact = 0;
            else l = nl;
        }
        if (exact && g > 0) content = cf_make(allneg ? -g : g, l);
    } else if (allneg) {
        content = cf_int(-1);
    }
    return content;
}

/* The gcd monomial of Q into s->tmp3: the atoms in every term, with
 * exponents of one sign, at their smallest power.  Its length, or -1. */
static long gcd_monomial(st *s, const poly *Q)
{
    const term *t0 = &Q->t[0];
    size_t i, j, ncand = 0;
    if (t0->len + 1 > s->ctmp3) {
        void *p = st_grow(s, s->tmp3, &s->ctmp3, t0->len + 1, sizeof *s->tmp3);
        if (!p) return -1;
        s->tmp3 = p;
    }
    for (j = 0; j < t0->len; j++) {
        fac m = Q->f[t0->off + j];
        int ok = 1;
        for (i = 1; i < Q->nt && ok; i++) {
            const term *t = &Q->t[i];
            size_t a;
            ok = 0;
            for (a = 0; a < t->len; a++) {
                const fac *f = Q->f + t->off + a;
                if (f->atom != m.atom) continue;
                if ((f->en > 0) == (m.en > 0)) {
                    ok = 1;
                    if (m.en > 0 ? exp_lt(f->en, f->ed, m.en, m.ed) : exp_lt(m.en, m.ed, f->en, f->ed)) {
                        m.en = f->en;
                        m.ed = f->ed;
                    }
                }
                break;
            }
        }
        if (ok) s->tmp3[ncand++] = m;
    }
    return (long)ncand;
}

/* Q / (content * the monomial s->tmp3[0..ncand)), or NULL. */
static poly *divide_out(st *s, const poly *Q, cf content, size_t ncand)
{
    poly *R = sd__poly_new(s);
    fac *inv;
    size_t cinv = 0, i, j;
    cf ic = cf_inv(content);
    if (!R) return NULL;
    inv = st_grow(s, NULL, &cinv, ncand + 1, sizeof(fac));
    if (!inv) return NULL;
    for (j = 0; j < ncand; j++) {
        inv[j] = s->tmp3[j];
        inv[j].en = -inv[j].en;
    }
    for (i = 0; i < Q->nt; i++) {
        const term *t = &Q->t[i];
        long len;
        GROWN(s, s->tmp1, s->ctmp1, t->len + ncand + 1);
        len = sd__mono_mul(s, Q->f + t->off, t->len, inv, ncand, s->tmp1);
        if (len < 0 || !sd__poly_insert(s, R, cf_mul(t->c, ic), s->tmp1, (size_t)len)) {
            sd_ctx_dealloc(s->ctx, inv, cinv * sizeof(fac));
            return NULL;
        }
    }
    sd_ctx_dealloc(s->ctx, inv, cinv * sizeof(fac));
    sd__poly_finish(s, R);
    return R;
}

/* The atom with a positive exponent in most terms of R (at least two; ties:
 * the smaller power, then the smaller atom node), its smallest power in
 * *ben / *bed; -1 if none, -2 on failure. */
static long most_common_atom(st *s, const poly *R, int32_t *ben, int32_t *bed)
{
    size_t best_cnt = 1, a, i, j;
    long best = -1;
    size_t *cnt = sd_ctx_alloc(s->ctx, (s->natoms + 1) * sizeof(size_t));
    fac *mn = sd_ctx_alloc(s->ctx, (s->natoms + 1) * sizeof(fac));
    *ben = 0;
    *bed = 1;
    if (!cnt || !mn) {
        sd_ctx_dealloc(s->ctx, cnt, (s->natoms + 1) * sizeof(size_t));
        sd_ctx_dealloc(s->ctx, mn, (s->natoms + 1) * sizeof(fac));
        s->failed = 1;
        return -2;
    }
    memset(cnt, 0, (s->natoms + 1) * sizeof(size_t));
    for (i = 0; i < R->nt; i++) {
        const term *t = &R->t[i];
        for (j = 0; j < t->len; j++) {
            const fac *f = R->f + t->off + j;
            if (f->en <= 0) continue;
            if (cnt[f->atom] == 0 || exp_lt(f->en, f->ed, mn[f->atom].en, mn[f->atom].ed)) mn[f->atom] = *f;
            cnt[f->atom]++;
        }
    }
    for (a = 0; a < s->natoms; a++) {
        if (cnt[a] < 2) continue;
        if (best < 0 || cnt[a] > best_cnt ||
            (cnt[a] == best_cnt &&
             (exp_lt(*ben, *bed, mn[a].en, mn[a].ed) ||
              (!exp_lt(mn[a].en, mn[a].ed, *ben, *bed) &&
               sd_expr_cmp(s->atoms[a].node, s->atoms[best].node) < 0)))) {
            best = (long)a;
            best_cnt = cnt[a];
            *ben = mn[a].en;
            *bed = mn[a].ed;
        }
    }
    sd_ctx_dealloc(s->ctx, cnt, (s->natoms + 1) * sizeof(size_t));
    sd_ctx_dealloc(s->ctx, mn, (s->natoms + 1) * sizeof(fac));
    return best;
}

static sd_expr *factor_poly(st *s, const poly *Q, int depth);

/* R as at^(ben/bed) * (the terms with atom at, divided) + the others,
 * each factored in turn. */
static sd_expr *split_on_atom(st *s, const poly *R, uint32_t at, int32_t ben, int32_t bed, int depth)
{
    poly *W = sd__poly_new(s), *Rest = sd__poly_new(s);
    fac d;
    sd_expr *wn, *rn;
    size_t i, j;
    if (!W || !Rest) return NULL;
    d.atom = at;
    d.en = -ben;
    d.ed = bed;
    for (i = 0; i < R->nt; i++) {
        const term *t = &R->t[i];
        int has = 0;
        for (j = 0; j < t->len; j++)
            if (R->f[t->off + j].atom == at && R->f[t->off + j].en > 0) has = 1;
        if (has) {
            long len;
            GROWN(s, s->tmp1, s->ctmp1, t->len + 2);
            len = sd__mono_mul(s, R->f + t->off, t->len, &d, 1, s->tmp1);
            if (len < 0 || !sd__poly_insert(s, W, t->c, s->tmp1, (size_t)len)) return NULL;
        } else if (!sd__poly_insert(s, Rest, t->c, R->f + t->off, t->len)) {
            return NULL;
        }
    }
    sd__poly_finish(s, W);
    sd__poly_finish(s, Rest);
    d.en = ben;
    wn = sd_expr_mul(s->ctx, sd__fac_node(s, &d), factor_poly(s, W, depth + 1));
    rn = factor_poly(s, Rest, depth + 1);
    return sd_expr_add(s->ctx, wn, rn);
}

static sd_expr *factor_poly(st *s, const poly *Q, int depth)
{
    cf content;
    long ncand, best;
    int32_t ben, bed;
    poly *R;
    sd_expr *gm, *body;
    if (!Q) return NULL;
    if (Q->nt == 0) return s->ctx->zero;
    if (Q->nt == 1 || depth > 200) return sd__poly_node(s, Q);
    content = poly_content(Q);
    ncand = gcd_monomial(s, Q);
    if (ncand < 0) return NULL;
    gm = sd__mono_node(s, content, s->tmp3, (size_t)ncand);
    if (!gm) return NULL;
    R = divide_out(s, Q, content, (size_t)ncand);
    if (!R) return NULL;
    best = most_common_atom(s, R, &ben, &bed);
    if (best == -2) return NULL;
    body = best < 0 ? sd__poly_node(s, R) : split_on_atom(s, R, (uint32_t)best, ben, bed, depth);
    return sd_expr_mul(s->ctx, gm, body);
}

/* ------------------------------------------------------------------------ */
/* Textbook forms of the collected entry                                     */

/* The state groups of the collected entry: the coefficient polynomial Q of
 * one state monomial (st facs in the pool at off, len), its rational content
 * c and the node of Q / c, equal between groups whose coefficients differ
 * only by a rational factor. */
typedef struct sgroup {
    poly *Q, *Qb;
    sd_expr *sn, *base;
    cf c;
    size_t off, len;
} sgroup;

/* Past this many atoms a quadratic form is not tried as a square. */
#define SQUARE_MAX_ATOMS 8

static int cf_eq(cf a, cf b) { return !a.real && !b.real && cf_is_zero(cf_add(a, cf_neg(b))); }

/* The index of atom a in v[0..*n), appended when absent; -1 when full. */
static int atom_slot(uint32_t *v, size_t *n, uint32_t a)
{
    size_t i;
    for (i = 0; i < *n; i++)
        if (v[i] == a) return (int)i;
    if (*n == SQUARE_MAX_ATOMS) return -1;
    v[*n] = a;
    return (int)(*n)++;
}

/* A square a (x_1 + l_2 x_2 + ...)^2 over plain atoms x_i, with rational a
 * and l_i, of which I is a part (the spring's 1/2 k q1^2 - k q1 q2 +
 * 1/2 k q2^2 = 1/2 k (q1 - q2)^2 once k is factored out), or NULL.  The
 * square terms x_i^2 that I lacks are in miss[0..*nmiss): the caller takes
 * them from the other groups of the entry (the arm's 1/2 m2 a2^2 theta1_dot^2
 * from theta1_dot^2's coefficient) or gives the square up. */
typedef struct sqmiss {
    uint32_t atom;
    cf c;
} sqmiss;

static sd_expr *linear_square(st *s, const poly *I, sqmiss *miss, size_t *nmiss)
{
    uint32_t at[SQUARE_MAX_ATOMS];
    cf c[SQUARE_MAX_ATOMS][SQUARE_MAX_ATOMS], l[SQUARE_MAX_ATOMS], a;
    unsigned char has[SQUARE_MAX_ATOMS];
    sd_expr *v[SQUARE_MAX_ATOMS];
    size_t na = 0, i, j, p = SQUARE_MAX_ATOMS;
    *nmiss = 0;
    if (I->nt < 2) return NULL;
    memset(has, 0, sizeof has);
    for (i = 0; i < SQUARE_MAX_ATOMS; i++)
        for (j = 0; j < SQUARE_MAX_ATOMS; j++) c[i][j] = cf_int(0);
    for (i = 0; i < I->nt; i++) {
        const term *t = &I->t[i];
        const fac *f = I->f + t->off;
        int x, y;
        if (t->c.real) return NULL;
        if (t->len == 1 && f[0].en == 2 && f[0].ed == 1) {
            x = y = atom_slot(at, &na, f[0].atom);
        } else if (t->len == 2 && f[0].en == 1 && f[0].ed == 1 && f[1].en == 1 && f[1].ed == 1) {
            x = atom_slot(at, &na, f[0].atom);
            y = atom_slot(at, &na, f[1].atom);
        } else {
            return NULL;
        }
        if (x < 0 || y < 0 || s->atoms[f[0].atom].kind != A_PLAIN ||
            s->atoms[f[t->len - 1].atom].kind != A_PLAIN)
            return NULL;
        /* c holds the symmetric matrix: the x_i x_j term is c_ij + c_ji */
        if (x == y) {
            c[x][x] = t->c;
            has[x] = 1;
        } else {
            c[x][y] = c[y][x] = cf_mul(t->c, cf_make(1, 2));
        }
    }
    if (na < 2) return NULL;
    /* the pivot: the first atom with its square in print order */
    for (i = 0; i < na; i++)
        if (has[i] && (p == SQUARE_MAX_ATOMS || sd_expr_cmp(s->atoms[at[i]].node, s->atoms[at[p]].node) < 0))
            p = i;
    if (p == SQUARE_MAX_ATOMS) return NULL;
    a = c[p][p];
    for (i = 0; i < na; i++) {
        l[i] = cf_mul(c[p][i], cf_inv(a));
        if (cf_is_zero(l[i])) return NULL; /* x_i unrelated to the pivot */
    }
    for (i = 0; i < na; i++)
        for (j = 0; j < na; j++) {
            cf want = cf_mul(a, cf_mul(l[i], l[j]));
            if (i == j && !has[i]) {
                miss[*nmiss].atom = at[i];
                miss[(*nmiss)++].c = want;
            } else if (!cf_eq(c[i][j], want)) {
                return NULL;
            }
        }
    /* the linear form leads with +1 in print order, as a textbook writes it */
    for (i = 0, j = 0; i < na; i++)
        if (sd_expr_cmp(s->atoms[at[i]].node, s->atoms[at[j]].node) < 0) j = i;
    a = cf_mul(a, cf_mul(l[j], l[j]));
    for (i = 0; i < na; i++) v[i] = sd_expr_mul(s->ctx, sd__cf_node(s, cf_mul(l[i], cf_inv(l[j]))),
                                                s->atoms[at[i]].node);
    return sd_expr_mul(s->ctx, sd__cf_node(s, a), sd_expr_powi(s->ctx, sd_expr_add_n(s->ctx, na, v), 2));
}

/* The length of e as `symdyn text` prints it: what "shorter" means for a
 * printing form. */
static size_t text_len(sd_ctx *ctx, const sd_expr *e)
{
    sd_buf b;
    size_t n;
    sd_buf_init(&b, ctx);
    n = sd_print_text(e, &b) == SD_OK ? b.len : (size_t)-1;
    sd_buf_free(&b);
    return n;
}

/* Whether the state monomial of group g is a product of two plain atoms. */
static int group_quadratic(const st *s, const sgroup *g, const fac *pool)
{
    const fac *f = pool + g->off;
    size_t i;
    int32_t deg = 0;
    for (i = 0; i < g->len; i++) {
        if (s->atoms[f[i].atom].kind != A_PLAIN || f[i].ed != 1) return 0;
        deg += f[i].en;
    }
    return deg == 2;
}

/* Where the class's square lacks the square terms miss[0..nmiss), takes
 * each from the coefficient Q_h of the group h of that x^2 (outside the
 * class, still printed on its own) when Q_h holds c K whole: the new Q_h
 * into *took (its group in *tookg); 0 when some is not there. */
static int borrow_squares(st *s, const sgroup *G, size_t ng, const fac *pool, sd_expr *const *parts,
                          const unsigned char *inclass, const sgroup *K, const sqmiss *miss, size_t nmiss,
                          poly **took, size_t *tookg)
{
    size_t k, h;
    for (k = 0; k < nmiss; k++) {
        poly *D;
        for (h = 0; h < ng; h++) {
            const fac *f = pool + G[h].off;
            if (!inclass[h] && G[h].len == 1 && f[0].atom == miss[k].atom && f[0].en == 2 && f[0].ed == 1 &&
                parts[h] && parts[h] != s->ctx->zero)
                break;
        }
        if (h == ng) return 0;
        D = sd__poly_new(s);
        if (!D || !sd__poly_addto(s, D, G[h].Q, cf_int(1)) ||
            !sd__poly_addto(s, D, K->Qb, cf_neg(miss[k].c)))
            return 0;
        sd__poly_finish(s, D);
        if (D->nt + K->Qb->nt != G[h].Q->nt) return 0; /* not all of c K was there */
        took[k] = D;
        tookg[k] = h;
    }
    return 1;
}

/* K (the factored Qb of group g) times the sum I, with I's rational content
 * and sign in front (1/2 m (q1_dot^2 + q1^2 q2_dot^2), -k (q1 - q2)). */
static sd_expr *times_sum(st *s, const poly *Qb, const poly *I)
{
    cf ci = poly_content(I);
    poly *J = divide_out(s, I, ci, 0);
    sd_expr *plain, *sound, *in;
    if (!J) return NULL;
    plain = sd__poly_node(s, J);
    sound = sd__trig_sound_const(s->ctx, plain);
    in = sound != plain ? sound : factor_poly(s, J, 0);
    if (in && sd_expr_kind(in) == SD_ADD && !ci.real) {
        /* printed with a leading minus: the minus goes in front */
        sd_buf b;
        sd_buf_init(&b, s->ctx);
        if (sd_print_text(in, &b) == SD_OK && b.len && b.data[0] == '-') {
            ci = cf_neg(ci);
            in = sd_expr_neg(s->ctx, in);
        }
        sd_buf_free(&b);
    }
    return sd_expr_mul_n(s->ctx, 3, (sd_expr *[]){sd__cf_node(s, ci), factor_poly(s, Qb, 0), in});
}

/* Step 4: the groups whose coefficients are one coefficient K up to a
 * rational factor, printed as K times their sum where that is shorter
 * (k q1 - k q2 = k (q1 - q2); M g l - M g l cos(q1) = M g l (1 - cos(q1)));
 * the sum's quadratic part as a square where it is one, and its
 * 1 - cos^2 as sin^2 (trig_form.c).  A purely numeric K only takes
 * squares: greedy factoring of numbers alone seldom reads better.
 * parts[g] is replaced; 0 on failure. */
static int merge_groups(st *s, sgroup *G, size_t ng, const fac *pool, sd_expr **parts)
{
    unsigned char *done = sd_ctx_alloc(s->ctx, ng + 1), *inclass = sd_ctx_alloc(s->ctx, ng + 1);
    size_t *mem = sd_ctx_alloc(s->ctx, (ng + 1) * sizeof(size_t));
    sd_expr **olds = sd_ctx_alloc(s->ctx, (ng + SQUARE_MAX_ATOMS + 1) * sizeof(*olds));
    size_t g, h, k, nm;
    int ok = done && mem && olds && inclass;
    if (ok) memset(done, 0, ng + 1);
    for (g = 0; g < ng && ok; g++) {
        poly *Iq, *Ir, *took[SQUARE_MAX_ATOMS];
        sd_expr *sq = NULL, *main, *cand, *old, *newh[SQUARE_MAX_ATOMS];
        sqmiss miss[SQUARE_MAX_ATOMS];
        size_t nmiss = 0, tookg[SQUARE_MAX_ATOMS], nold;
        int numeric;
        if (done[g]) continue;
        nm = 0;
        memset(inclass, 0, ng + 1);
        for (h = g; h < ng; h++)
            if (!done[h] && G[h].base == G[g].base) {
                mem[nm++] = h;
                done[h] = inclass[h] = 1;
            }
        if (nm < 2) continue;
        numeric = sd_expr_kind(G[g].base) == SD_NUM;
        Iq = sd__poly_new(s);
        Ir = sd__poly_new(s);
        if (!Iq || !Ir) {
            ok = 0;
            break;
        }
        for (k = 0; k < nm && ok; k++) {
            const sgroup *m = &G[mem[k]];
            ok = sd__poly_insert(s, group_quadratic(s, m, pool) ? Iq : Ir, m->c, pool + m->off, m->len);
        }
        if (!ok) break;
        sd__poly_finish(s, Iq);
        sq = linear_square(s, Iq, miss, &nmiss);
        if (sq && nmiss && !borrow_squares(s, G, ng, pool, parts, inclass, &G[g], miss, nmiss, took, tookg))
            sq = NULL;
        if (!sq) {
            nmiss = 0;
            if (numeric) continue;
            /* no square: the quadratic terms join the rest */
            for (k = 0; k < Iq->nt && ok; k++)
                ok = sd__poly_insert(s, Ir, Iq->t[k].c, Iq->f + Iq->t[k].off, Iq->t[k].len);
            if (!ok) break;
        }
        sd__poly_finish(s, Ir);
        main = sq ? sd_expr_mul(s->ctx, factor_poly(s, G[g].Qb, 0), sq) : NULL;
        if (!numeric && Ir->nt > 0) {
            sd_expr *rn = times_sum(s, G[g].Qb, Ir);
            main = main ? sd_expr_add(s->ctx, main, rn) : rn;
        }
        cand = main;
        /* the members that cand replaces: all, or with a numeric K the squares */
        for (k = h = 0; k < nm; k++)
            if (!numeric || group_quadratic(s, &G[mem[k]], pool)) mem[h++] = mem[k];
        nm = h;
        for (k = 0; k < nm; k++) olds[k] = parts[mem[k]];
        nold = nm;
        for (k = 0; k < nmiss; k++) {
            olds[nold++] = parts[tookg[k]];
            newh[k] = sd_expr_mul(s->ctx, factor_poly(s, took[k], 0), G[tookg[k]].sn);
            cand = sd_expr_add(s->ctx, cand, newh[k]);
        }
        old = sd_expr_add_n(s->ctx, nold, olds);
        if (!cand || !old) {
            ok = 0;
            break;
        }
        if (text_len(s->ctx, cand) <= text_len(s->ctx, old)) {
            for (k = 0; k < nm; k++) parts[mem[k]] = s->ctx->zero;
            parts[mem[0]] = main;
            for (k = 0; k < nmiss; k++) {
                /* the rest of Q_h prints on its own and stays out of later classes */
                parts[tookg[k]] = newh[k];
                G[tookg[k]].base = NULL;
                done[tookg[k]] = 1;
            }
        }
    }
    if (done) sd_ctx_dealloc(s->ctx, done, ng + 1);
    if (inclass) sd_ctx_dealloc(s->ctx, inclass, ng + 1);
    if (mem) sd_ctx_dealloc(s->ctx, mem, (ng + 1) * sizeof(size_t));
    if (olds) sd_ctx_dealloc(s->ctx, olds, (ng + SQUARE_MAX_ATOMS + 1) * sizeof(*olds));
    return ok;
}

sd_expr *sd_expr_compact(sd_ctx *ctx, sd_expr *e, size_t nstate, sd_expr *const *state)
{
    return sd__compact_work(ctx, e, nstate, state, 0, NULL);
}

/* One state group's part: its coefficient Q (= c Qb) factored, times the
 * state monomial sn, with the rational content c in front of the product
 * where that prints shorter (1/2*q_dot^2*(I_m*k_r^2 + l^2*m) rather than
 * q_dot^2*(1/2*I_m*k_r^2 + 1/2*l^2*m): the builder would otherwise spread
 * c over the sum). */
static sd_expr *content_first(st *s, const poly *Q, cf c, const poly *Qb, sd_expr *sn)
{
    sd_expr *plain = sd_expr_mul(s->ctx, factor_poly(s, Q, 0), sn), *front;
    if (!plain || !Qb || c.real || cf_is_one(c) || Qb->nt < 2) return plain;
    front = sd_expr_mul_n(s->ctx, 3, (sd_expr *[]){sd__cf_node(s, c), sn, factor_poly(s, Qb, 0)});
    return front && text_len(s->ctx, front) < text_len(s->ctx, plain) ? front : plain;
}

/* Steps 2-4 on the recombined entry rec: collect by the state-dependent
 * part, factor the coefficients, merge the groups of one coefficient; in
 * expand mode, so that recombined cos(q1 + q2) stays one atom.  *gaveup
 * is set when the work ran out (the caller prints e then). */
static sd_expr *collect_form(sd_ctx *ctx, sd_expr *rec, size_t nstate, sd_expr *const *state, size_t *work,
                             int *gaveup)
{
    st s2;
    poly *P2;
    sd_expr *r = NULL;
    unsigned char *isst = NULL;
    size_t i, *grp = NULL;
    long ng;
    sd__st_init(&s2, ctx, MODE_EXPAND, 0);
    s2.max_work = work ? *work : 0;
    P2 = sd__to_poly(&s2, rec);
    if (!P2 || !st_ok(&s2)) goto fail2;
    if (nstate > 0) {
        isst = sd_ctx_alloc(ctx, s2.natoms + 1);
        if (!isst) goto fail2;
        for (i = 0; i < s2.natoms; i++) {
            size_t j;
            isst[i] = 0;
            for (j = 0; j < nstate; j++)
                if (sd_expr_has(ctx, s2.atoms[i].node, state[j]) == 1) isst[i] = 1;
        }
    }
    grp = sd_ctx_alloc(ctx, (P2->nt + 1) * sizeof(size_t));
    if (!grp) goto fail2;
    ng = sd__group_terms(&s2, P2, key_state, isst, grp);
    if (ng < 0) goto fail2;
    {
        sd_expr **parts = sd_ctx_alloc(ctx, ((size_t)ng + 1) * sizeof(*parts));
        sgroup *G = sd_ctx_alloc(ctx, ((size_t)ng + 1) * sizeof(*G));
        fac *pool = NULL;
        size_t g, npool = 0, cpool = 0;
        if (!parts || !G) {
            if (parts) sd_ctx_dealloc(ctx, parts, ((size_t)ng + 1) * sizeof(*parts));
            if (G) sd_ctx_dealloc(ctx, G, ((size_t)ng + 1) * sizeof(*G));
            goto fail2;
        }
        for (g = 0; g < (size_t)ng && st_ok(&s2); g++) {
            poly *Q = sd__poly_new(&s2);
            sd_expr *sn = NULL;
            if (!Q) break;
            for (i = 0; i < P2->nt; i++) {
                const term *t = &P2->t[i];
                size_t j, k = 0;
                if (grp[i] != g) continue;
                /* not GROWN, whose return would leak what this loop holds */
                if (t->len + 1 > s2.ctmp1) {
                    void *q = st_grow(&s2, s2.tmp1, &s2.ctmp1, t->len + 1, sizeof(fac));
                    if (!q) break;
                    s2.tmp1 = q;
                }
                for (j = 0; j < t->len; j++)
                    if (!isst || !isst[P2->f[t->off + j].atom]) s2.tmp1[k++] = P2->f[t->off + j];
                if (!sd__poly_insert(&s2, Q, t->c, s2.tmp1, k)) break;
                if (!sn) {
                    size_t len = key_state(&s2, P2, i, isst);
                    void *q = st_grow(&s2, pool, &cpool, npool + len + 1, sizeof(fac));
                    if (!q) break;
                    pool = q;
                    memcpy(pool + npool, s2.tmp4, len * sizeof(fac));
                    G[g].off = npool;
                    G[g].len = len;
                    npool += len;
                    sn = sd__mono_node(&s2, cf_int(1), s2.tmp4, len);
                }
            }
            sd__poly_finish(&s2, Q);
            G[g].Q = Q;
            G[g].sn = sn;
            G[g].c = poly_content(Q);
            G[g].Qb = divide_out(&s2, Q, G[g].c, 0);
            G[g].base = G[g].Qb ? sd__poly_node(&s2, G[g].Qb) : NULL;
            parts[g] = content_first(&s2, Q, G[g].c, G[g].Qb, sn);
            if ((!parts[g] || !G[g].base) && !s2.abandoned) s2.failed = 1;
        }
        if (st_ok(&s2) && nstate > 0 && !merge_groups(&s2, G, (size_t)ng, pool, parts) && !s2.abandoned)
            s2.failed = 1;
        if (st_ok(&s2)) r = sd_expr_add_n(ctx, (size_t)ng, parts);
        sd_ctx_dealloc(ctx, parts, ((size_t)ng + 1) * sizeof(*parts));
        sd_ctx_dealloc(ctx, G, ((size_t)ng + 1) * sizeof(*G));
        if (pool) sd_ctx_dealloc(ctx, pool, cpool * sizeof(fac));
    }
fail2:
    st_charge(&s2, work);
    /* abandoned with no error in ctx is the budget, even where the
     * conversion also marked s2 failed on the way out */
    if (s2.abandoned && sd_ctx_status(ctx) == SD_OK) *gaveup = 1;
    if (isst) sd_ctx_dealloc(ctx, isst, s2.natoms + 1);
    if (grp) sd_ctx_dealloc(ctx, grp, (P2 ? P2->nt + 1 : 1) * sizeof(size_t));
    sd__st_free(&s2);
    if (!r && !*gaveup && sd_ctx_status(ctx) == SD_OK) sd__fail(ctx, SD_ENOMEM, "sd_expr_compact: out of memory");
    return r;
}

sd_expr *sd__compact_work(sd_ctx *ctx, sd_expr *e, size_t nstate, sd_expr *const *state,
                          size_t max_terms, size_t *work)
{
    st s1;
    poly *P;
    sd_expr *n, *rec[3] = {NULL, NULL, NULL}, *r;
    size_t i;
    int mixed = 0, gaveup = 0;
    if (!e || sd_ctx_status(ctx) != SD_OK) return NULL;
    for (i = 0; i < nstate; i++)
        if (!state || !state[i]) return sd__fail(ctx, SD_EINVAL, "sd_expr_compact: NULL state symbol");
    n = sd__normal_work(ctx, e, max_terms, work);
    if (!n) return NULL;
    if (n == e && !(e->flags & SD_F_NORMAL)) return e; /* gave up (a bound) */
    if (work && *work == 0) return e;
    /* (1) trig recombination on the normal form; where it mixes double
     * angles with products of one angle, also each way throughout */
    sd__st_init(&s1, ctx, MODE_NORMAL, 0);
    s1.max_work = work ? *work : 0;
    sd__st_prime_pi(&s1);
    P = sd__to_poly(&s1, n);
    if (P && st_ok(&s1)) rec[0] = sd__trig_recombine(&s1, P, TRIG_SHORTER, &mixed);
    if (rec[0] && mixed) {
        rec[1] = sd__trig_recombine(&s1, P, TRIG_PRODUCTS, NULL);
        rec[2] = sd__trig_recombine(&s1, P, TRIG_MULTIPLES, NULL);
    }
    st_charge(&s1, work);
    if (s1.abandoned && sd_ctx_status(ctx) == SD_OK) {
        sd__st_free(&s1);
        return e;
    }
    sd__st_free(&s1);
    if (work && *work == 0) return e;
    if (!rec[0] || (mixed && (!rec[1] || !rec[2]))) {
        if (sd_ctx_status(ctx) == SD_OK) sd__fail(ctx, SD_ENOMEM, "sd_expr_compact: out of memory");
        return NULL;
    }
    /* the work ran out: e as it is, as the other bounds give it */
    r = collect_form(ctx, rec[mixed ? 1 : 0], nstate, state, work, &gaveup);
    if (gaveup) return e;
    if (mixed && r && !(work && *work == 0)) {
        /* one way throughout, the shorter in print (products on a tie) */
        sd_expr *b = collect_form(ctx, rec[2], nstate, state, work, &gaveup);
        if (b && !gaveup && text_len(ctx, b) < text_len(ctx, r)) r = b;
    }
    return r;
}
