/*
 * src/lagrange/line_frames.c -- the same robot on frames chosen along its
 * joint axes (modified Denavit-Hartenberg frames where the geometry allows),
 * for the recursions of rnea.c and composite.c.
 *
 * Why: a robot exported from CAD places each joint frame where the designer
 * did (arbitrary rpy, axes off x/y/z).  The recursions then pass every
 * velocity, acceleration and force through a dense constant rotation and a
 * dense offset per joint, and a skew axis is a dense Rodrigues matrix of
 * sin q and cos q.  Frames are not physics: any frame fixed to a body
 * describes the same motion.  Choosing, per joint, a frame whose z axis is
 * the joint axis, whose origin is the foot of the common normal with the
 * parent's axis and whose x axis lies along the common normal with the next
 * joint's axis (what symbolic Newton-Euler generators do: Khalil & Kleinfinger
 * frames, RobCoGen's link frames), the transform between successive joints
 * becomes Tx(a) Tz(d) Rz(beta) Rx(alpha) Rz(q + theta0), with beta = 0 along
 * a chain: a joint rotation costs 4 multiplications and 2 additions per
 * vector, the constant rotation as many, the offset two entries.  The bodies
 * carry the difference: their centres of mass and inertias are re-expressed
 * in the new frames, which costs nothing at run time when they are numbers.
 *
 * So this applies only where all of the geometry and the inertia are numbers
 * (a CAD export, not a lecture model with symbolic lengths): the new
 * constants are doubles (angles from atan2, distances from the common
 * normals), exact to rounding, but for right angles, which stay exact
 * (k pi/2: their cosines and sines are the structural zeros and signs of
 * the recursions).  derive.c offers the recursions on this model as further
 * candidates and keeps the cheapest form, as everywhere else.
 */
#include "lagrange/frames.h"
#include "lagrange/rnea.h"

#include <float.h>
#include <math.h>
#include <string.h>

/* Below this a computed length, angle or sine is taken for zero: the
 * geometry comes from decimals with six digits, so what rounds to this is
 * an exact zero of the design (parallel axes, an offset of 0). */
#define LF_EPS 1e-10

/* x_to = R x_from + p */
typedef struct rigid {
    long double R[9], p[3];
} rigid;

typedef struct lfctx {
    sd_model *m;
    sd_ctx *ctx;
    rigid *fend; /* per frame: old frame coordinates -> new frame coordinates */
} lfctx;

#define LF_PI 3.14159265358979323846264338327950288L

/* The value of a constant: an exact rational (what URDF decimals are) or a
 * rational multiple of pi (its snapped right angles) to long double
 * precision, so that the constants computed from it (the angles above all:
 * sin(q + theta0) for a q near a multiple of pi is small) are good to the
 * last bit of a double, and so that rot() can tell a right angle. */
static int num(sd_ctx *ctx, sd_expr *e, long double *v)
{
    double d;
    int64_t nu, de;
    *v = 0; /* callers that ignore a failure read a defined 0, never garbage */
    if (!e || sd_expr_eval(ctx, e, 0, NULL, NULL, &d) != SD_OK || !isfinite(d)) return 0;
    *v = d;
    if (sd_expr_kind(e) == SD_NUM) {
        sd_expr_num_value(e, &nu, &de), *v = (long double)nu / (long double)de;
    } else if (e == sd_expr_pi(ctx)) { /* hash-consed: the one pi node */
        *v = LF_PI;
    } else if (sd_expr_kind(e) == SD_MUL && sd_expr_npairs(e) == 1 && sd_expr_kind(sd_expr_coef(e)) == SD_NUM &&
               sd_expr_pair_expr(e, 0) == sd_expr_pi(ctx) && sd_expr_is_one(sd_expr_pair_num(e, 0))) {
        sd_expr_num_value(sd_expr_coef(e), &nu, &de), *v = (long double)nu / (long double)de * LF_PI;
    }
    return 1;
}

/* Running error analysis (Higham, "Accuracy and stability of numerical
 * algorithms", 3.3): a number with a bound on its distance from the
 * design's exact value, carried through every operation, so that a sum
 * that cancels (the regrouped first moments: masses times link offsets
 * against centres of mass) can be told from a small value. */
typedef struct lfx {
    long double v, e;
} lfx;

#define LF_U (LDBL_EPSILON / 2) /* the unit roundoff of long double */
static const lfx LX_ZERO = {0, 0};

static lfx lx_add(lfx a, lfx b)
{
    lfx r;
    r.v = a.v + b.v;
    r.e = a.e + b.e + LF_U * fabsl(r.v);
    return r;
}

static lfx lx_neg(lfx a) { return (lfx){-a.v, a.e}; }
static lfx lx_sub(lfx a, lfx b) { return lx_add(a, lx_neg(b)); }
static lfx lx_half(lfx a) { return (lfx){a.v / 2, a.e / 2}; }

static lfx lx_mul(lfx a, lfx b)
{
    lfx r;
    r.v = a.v * b.v;
    r.e = fabsl(a.v) * b.e + fabsl(b.v) * a.e + a.e * b.e + LF_U * fabsl(r.v);
    return r;
}

/* A constant with its error: an exact rational or multiple of pi is off by
 * its conversion to long double; a double (what the line frames write
 * where no exact value is known) is a rounding of the design's value. */
static lfx num_x(sd_ctx *ctx, sd_expr *e)
{
    lfx r = {0, 0};
    if (!num(ctx, e, &r.v)) return r;
    r.e = fabsl(r.v) * (sd_expr_kind(e) == SD_NUM ? LF_U : sd_expr_kind(e) == SD_REAL ? DBL_EPSILON : 4 * LF_U);
    return r;
}

/* x as a constant: 0 where that is within its error bound (the zero of the
 * design: a sum that cancels leaves rounding noise, which would be a term
 * where the exact value has none, a rounding floor of a torque at rest);
 * a short decimal (sums of products of a URDF's decimals along axes at
 * right angles) where x is that decimal to long double precision, exact: it
 * prints as the user's numbers do, not as 17 digits.  Else the double.
 * (Decimals within the bound instead: doubles of twelve digits became
 * fractions of twelve digits, which the LaTeX listings print as \frac and
 * which shared differently in the lowering: UR5 M 166 -> 171.) */
static sd_expr *lf_number(sd_ctx *ctx, lfx x)
{
    long double v, p = 1;
    int k;
    /* twice the bound: the bound's own arithmetic rounds too */
    if (fabsl(x.v) <= 2 * x.e) return sd_expr_int(ctx, 0);
    for (k = 0; k <= 12; k++, p *= 10) {
        v = x.v * p;
        if (fabsl(v) < 1e15L && fabsl(v - roundl(v)) <= 64 * LDBL_EPSILON * fabsl(v))
            return sd_expr_rational(ctx, (int64_t)llroundl(v), (int64_t)llroundl(p));
    }
    return sd_expr_real(ctx, (double)x.v);
}

/* Within this of a multiple of pi/2 an angle is that right angle: the
 * URDF reader snaps its angles to them, and what the geometry makes of them
 * in long double is off by a few units of 1e-19. */
#define LF_RIGHT 1e-15L

/* 1 and the multiple k (mod 4) if th is a right angle k pi/2. */
static int right_angle(long double th, int *k)
{
    long double r = roundl(th / (LF_PI / 2));
    if (fabsl(th - r * (LF_PI / 2)) > LF_RIGHT || fabsl(r) > 1e6L) return 0;
    *k = (int)(((long long)r % 4 + 4) % 4);
    return 1;
}

/* cos and sin of th, exact (0, +-1) for a right angle: cosl(pi/2) would be
 * 1e-19, which no structural zero of the recursions survives. */
static void sincos_exact(long double th, long double *c, long double *s)
{
    static const signed char C[4] = {1, 0, -1, 0}, S[4] = {0, 1, 0, -1};
    int k;
    if (right_angle(th, &k)) *c = C[k], *s = S[k];
    else *c = cosl(th), *s = sinl(th);
}

static void rigid_id(rigid *t)
{
    int k;
    for (k = 0; k < 9; k++) t->R[k] = k % 4 == 0;
    for (k = 0; k < 3; k++) t->p[k] = 0;
}

static void mat_vec(const long double *R, int transpose, const long double *v, long double *out)
{
    long double r[3];
    int i;
    for (i = 0; i < 3; i++)
        r[i] = transpose ? R[i] * v[0] + R[3 + i] * v[1] + R[6 + i] * v[2]
                         : R[3 * i] * v[0] + R[3 * i + 1] * v[1] + R[3 * i + 2] * v[2];
    memcpy(out, r, sizeof r);
}

/* C = A B (transpose_a: A^T B), 3x3 row-major; C may alias neither. */
static void mat_mul(const long double *A, int transpose_a, const long double *B, long double *C)
{
    int i, k, q;
    for (i = 0; i < 3; i++)
        for (k = 0; k < 3; k++) {
            long double s = 0;
            for (q = 0; q < 3; q++) s += (transpose_a ? A[q * 3 + i] : A[i * 3 + q]) * B[q * 3 + k];
            C[i * 3 + k] = s;
        }
}

static void cross(const long double *a, const long double *b, long double *out)
{
    long double r[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    memcpy(out, r, sizeof r);
}

static long double dot(const long double *a, const long double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static long double unit(long double *v)
{
    long double n = sqrtl(dot(v, v));
    int k;
    if (n > LF_EPS)
        for (k = 0; k < 3; k++) v[k] /= n;
    return n;
}

/* The elementary rotation about x, y, z (k = 0, 1, 2) or about u, as parent
 * = R child. */
static void rot(int k, const long double *u, long double th, long double *R)
{
    long double c, s, a[3] = {0, 0, 0};
    int i, j;
    sincos_exact(th, &c, &s);
    if (k < 3) a[k] = 1;
    else memcpy(a, u, sizeof a);
    /* Rodrigues: c I + s [a]x + (1 - c) a a^T */
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) R[i * 3 + j] = (i == j ? c : 0) + (1 - c) * a[i] * a[j];
    R[1] -= s * a[2], R[2] += s * a[1], R[3] += s * a[2];
    R[5] -= s * a[0], R[6] -= s * a[1], R[7] += s * a[0];
}

/* The axis of x as a unit vector; 0 if a component is not a number. */
static int xaxis(sd_ctx *ctx, const sd_xform *x, long double *u)
{
    int k;
    u[0] = u[1] = u[2] = 0;
    switch (x->kind) {
    case SD_ROT_X: case SD_TRANS_X: u[0] = 1; return 1;
    case SD_ROT_Y: case SD_TRANS_Y: u[1] = 1; return 1;
    case SD_ROT_Z: case SD_TRANS_Z: u[2] = 1; return 1;
    default:
        for (k = 0; k < 3; k++)
            if (!num(ctx, x->axis[k], &u[k])) return 0;
        return unit(u) > LF_EPS;
    }
}

/* The coordinate x moves (-1: none; -2: not linear in one coordinate with a
 * numeric coefficient, or a constant that is not a number). */
static long xcoord(const sd_model *m, const sd_xform *x)
{
    size_t j;
    long k = -1;
    long double v;
    for (j = 0; j < m->coords.n; j++) {
        sd_expr *d;
        if (!sd_expr_has(m->ctx, x->amount, m->coords.v[j].q)) continue;
        d = sd_expr_diff(m->ctx, x->amount, m->coords.v[j].q);
        if (k != -1 || !num(m->ctx, d, &v)) return -2;
        k = (long)j;
    }
    if (k == -1 && !num(m->ctx, x->amount, &v)) return -2;
    return k;
}

/* t = t followed by the constant transform x: t maps the parent side of x
 * to some coordinates, the result maps its child side there. */
static void compose_const(sd_ctx *ctx, rigid *t, const sd_xform *x)
{
    long double u[3], a = 0;
    int k;
    num(ctx, x->amount, &a);
    xaxis(ctx, x, u);
    if (sd__xform_is_rotation(x)) {
        long double R[9], TR[9];
        rot(x->kind == SD_ROT_AXIS ? 3 : (int)x->kind - (int)SD_ROT_X, u, a, R);
        mat_mul(t->R, 0, R, TR);
        memcpy(t->R, TR, sizeof TR);
    } else {
        long double d[3] = {a * u[0], a * u[1], a * u[2]}, e[3];
        mat_vec(t->R, 0, d, e);
        for (k = 0; k < 3; k++) t->p[k] += e[k];
    }
}

/* The axis line (point p, direction v) of the first joint after the
 * transforms before k of frame fi, in the coordinates that acc maps the
 * current ones to; along the first child frame that reaches one.  0 if no
 * joint follows (a leaf). */
static int next_line(const lfctx *c, size_t fi, size_t k, rigid *acc, long double *p, long double *v)
{
    const sd__frame *f = &c->m->frames.v[fi];
    size_t i;
    for (; k < f->n; k++) {
        const sd_xform *x = &f->x[k];
        if (xcoord(c->m, x) >= 0) {
            long double u[3];
            xaxis(c->ctx, x, u);
            memcpy(p, acc->p, sizeof acc->p);
            mat_vec(acc->R, 0, u, v);
            return 1;
        }
        compose_const(c->ctx, acc, x);
    }
    for (i = fi + 1; i < c->m->frames.n; i++)
        if (c->m->frames.v[i].parent == (int)fi) {
            rigid a2 = *acc;
            if (next_line(c, i, 0, &a2, p, v)) return 1;
        }
    return 0;
}

/* Denominator of the constant angles: exact rationals to 5e-16 rad. */
#define LF_ANGLE_DEN 1152921504606846976LL /* 2^60 */

/* An angle as lf_angle writes it (0 below LF_EPS, a right angle k pi/2 as
 * rot() recognises it). */
static long double lf_round(long double v)
{
    int k;
    if (fabsl(v) < LF_EPS) return 0;
    if (right_angle(v, &k)) return roundl(v / (LF_PI / 2)) * (LF_PI / 2);
    return (long double)llroundl(v * (long double)LF_ANGLE_DEN) / (long double)LF_ANGLE_DEN;
}

/* An angle as an exact number: a right angle as k pi/2, whose cosine and
 * sine the expressions fold to 0 and +-1 (structural zeros, no operations);
 * any other as a rational good to 1e-18 rad: in sin(q + theta0) near
 * q + theta0 = 0 an error of the angle is an error of the sine (of a torque
 * at rest), which a double's 1e-16 rad is at 1e-12 relative. */
static sd_expr *lf_angle(sd_ctx *ctx, long double v)
{
    int k;
    if (right_angle(v, &k))
        return sd_expr_mul(ctx, sd_expr_rational(ctx, (int64_t)roundl(v / (LF_PI / 2)), 2), sd_expr_pi(ctx));
    return sd_expr_rational(ctx, llroundl(v * (long double)LF_ANGLE_DEN), LF_ANGLE_DEN);
}

/* A constant transform into out unless it is the identity.  An angle is an
 * exact rational, not a double: cos and sin of an exact number stay
 * symbols until the lowering folds them, so cos(alpha) (f_y + f_z) stays a
 * product, where the double cos(alpha) would be distributed over the sum
 * and every force and acceleration component along a joint axis (which no
 * joint rotation multiplies by a sine or cosine of a coordinate) would be
 * flattened into one sum over all the joints beyond it. */
static void put(sd_ctx *ctx, sd_xform *out, size_t *n, sd_xform_kind kind, long double v)
{
    int angle = kind == SD_ROT_X || kind == SD_ROT_Y || kind == SD_ROT_Z;
    if (fabsl(v) < LF_EPS) return;
    memset(&out[*n], 0, sizeof *out);
    out[*n].kind = kind;
    out[*n].amount = angle ? lf_angle(ctx, v) : lf_number(ctx, (lfx){v, 0});
    (*n)++;
}

/* The joint x, transform k of frame fi, with t mapping its parent side to
 * the new coordinates of the joint before it: its new transforms into out,
 * and t mapping its child side to its own new frame. */
static void joint(const lfctx *c, size_t fi, size_t k, rigid *t, sd_xform *out, size_t *n)
{
    sd_ctx *ctx = c->ctx;
    const sd_xform *x = &c->m->frames.v[fi].x[k];
    long double u[3], w[3], o[3], ob[3], E[9], Rb[9], Ra[9], Rt[9], Q[9], tq[3], d[3];
    long double h, alpha, beta, th0 = 0;
    int revolute = sd__xform_is_rotation(x), j, split;
    xaxis(ctx, x, u);
    mat_vec(t->R, 0, u, w);
    unit(w);
    h = sqrtl(w[0] * w[0] + w[1] * w[1]);
    /* the origin: the foot on the axis of the common normal with the
     * current z axis; for (nearly) parallel axes, in the current xy plane */
    {
        long double s = h > 1e-6 ? (w[2] * t->p[2] - dot(t->p, w)) / (1 - w[2] * w[2]) : -t->p[2] / w[2];
        for (j = 0; j < 3; j++) o[j] = t->p[j] + s * w[j];
    }
    /* Rz(beta) Rx(alpha) takes z to the axis; beta puts x along the common
     * normal (the offset, for parallel axes) */
    if (h < 1e-12) {
        alpha = w[2] > 0 ? 0 : LF_PI;
        beta = sqrtl(o[0] * o[0] + o[1] * o[1]) > LF_EPS ? atan2l(o[1], o[0]) : 0;
    } else {
        alpha = atan2l(h, w[2]);
        beta = atan2l(w[0], -w[1]);
    }
    /* as put() writes them */
    beta = lf_round(beta);
    alpha = lf_round(alpha);
    rot(2, NULL, beta, Rb);
    rot(0, NULL, alpha, Ra);
    mat_mul(Rb, 0, Ra, E);
    mat_vec(Rb, 1, o, ob);
    put(ctx, out, n, SD_ROT_Z, beta);
    put(ctx, out, n, SD_TRANS_X, ob[0]);
    put(ctx, out, n, SD_TRANS_Y, ob[1]);
    put(ctx, out, n, SD_TRANS_Z, ob[2]);
    put(ctx, out, n, SD_ROT_X, alpha);
    if (revolute) {
        /* the angle offset puts x along the common normal with the next axis */
        rigid acc;
        long double p[3], v[3], xa[3], y[3], pz;
        rigid_id(&acc);
        if (next_line(c, fi, k + 1, &acc, p, v)) {
            cross(u, v, xa);
            if (unit(xa) <= 1e-6) {
                pz = dot(p, u);
                for (j = 0; j < 3; j++) xa[j] = p[j] - pz * u[j];
                if (unit(xa) <= LF_EPS) xa[0] = xa[1] = xa[2] = 0;
            }
            mat_vec(t->R, 0, xa, y);
            mat_vec(E, 1, y, y);
            if (fabsl(y[0]) + fabsl(y[1]) > LF_EPS) th0 = lf_round(atan2l(y[1], y[0]));
        }
    }
    /* Rz(q + theta0) = Rz(theta0) Rz(q): a right angle as a constant
     * rotation of its own, which costs nothing (its entries are 0 and +-1),
     * where sin(q + pi/2) would be a call or an addition theorem */
    split = th0 != 0 && right_angle(th0, &j);
    if (split) put(ctx, out, n, SD_ROT_Z, th0);
    memset(&out[*n], 0, sizeof *out);
    out[*n].kind = revolute ? SD_ROT_Z : SD_TRANS_Z;
    out[*n].amount = th0 != 0 && !split ? sd_expr_add(ctx, x->amount, lf_angle(ctx, th0)) : x->amount;
    (*n)++;
    /* old child side = Q new frame + tq, Q = R^T E Rz(th0), tq = R^T (o - p) */
    rot(2, NULL, th0, Rb);
    mat_mul(E, 0, Rb, Rt);
    mat_mul(t->R, 1, Rt, Q);
    for (j = 0; j < 3; j++) d[j] = o[j] - t->p[j];
    mat_vec(t->R, 1, d, tq);
    for (j = 0; j < 9; j++) t->R[j] = Q[(j % 3) * 3 + j / 3];
    mat_vec(t->R, 0, tq, t->p);
    for (j = 0; j < 3; j++) t->p[j] = -t->p[j];
}

/* 1 if every amount, axis and body of m is numbers and every moving
 * transform is c q_k + const (what this file and the recursions need). */
static int numeric_model(const sd_model *m)
{
    size_t i, k;
    long double v, u[3];
    if (m->points.n || m->kinetic.n) return 0;
    for (i = 0; i < m->frames.n; i++)
        for (k = 0; k < m->frames.v[i].n; k++)
            if (xcoord(m, &m->frames.v[i].x[k]) == -2 || !xaxis(m->ctx, &m->frames.v[i].x[k], u))
                return 0;
    for (i = 0; i < m->bodies.n; i++) {
        const sd__body *b = &m->bodies.v[i];
        if (!num(m->ctx, b->mass, &v)) return 0;
        for (k = 0; k < 3; k++)
            if (!num(m->ctx, b->com[k], &v)) return 0;
        for (k = 0; k < 9; k++)
            if (!num(m->ctx, b->inertia[k], &v)) return 0;
    }
    return 1;
}

/* A body in the new coordinates of its frame: c' = R c + p, I' = R I R^T. */
static void move_body(sd_ctx *ctx, const rigid *t, sd__body *b)
{
    long double c[3], I[9], RI[9], RIR[9];
    int k;
    for (k = 0; k < 3; k++) num(ctx, b->com[k], &c[k]);
    for (k = 0; k < 9; k++) num(ctx, b->inertia[k], &I[k]);
    mat_vec(t->R, 0, c, c);
    mat_mul(t->R, 0, I, RI);
    for (k = 0; k < 9; k++) {
        int r = k / 3, q = k % 3;
        RIR[k] = RI[r * 3] * t->R[q * 3] + RI[r * 3 + 1] * t->R[q * 3 + 1] + RI[r * 3 + 2] * t->R[q * 3 + 2];
    }
    /* a decimal of the URDF moved along axes at right angles stays that
     * decimal, exact (lf_number): doubles that cancel in the normal forms
     * leave terms of 1e-19 where the exact ones leave none */
    for (k = 0; k < 3; k++)
        b->com[k] = fabsl(c[k] + t->p[k]) < LF_EPS ? sd_expr_int(ctx, 0) : lf_number(ctx, (lfx){c[k] + t->p[k], 0});
    /* symmetric to the last bit */
    for (k = 0; k < 9; k++) {
        int r = k / 3, q = k % 3;
        long double e = r <= q ? RIR[k] : RIR[q * 3 + r];
        b->inertia[k] = fabsl(e) < LF_EPS * LF_EPS ? sd_expr_int(ctx, 0) : lf_number(ctx, (lfx){e, 0});
    }
}

/* The copy: the model (first, so that the pointer is the model's), and the
 * one block that holds every frame's new transforms. */
typedef struct lfmodel {
    sd_model m;
    sd_xform *x;
    size_t nx;
    sd_expr **mom; /* a twin's bodies' moments, SD__MOMENTS a body */
    size_t nmom;
    sd_model *twin[2]; /* sd__regrouped, built on first use */
    int shared;        /* a twin: the frames are its line-frames model's */
} lfmodel;

void sd__line_frames_free(sd_model *m)
{
    lfmodel *lf = (lfmodel *)m;
    sd_ctx *ctx;
    if (!lf) return;
    ctx = lf->m.ctx;
    sd__line_frames_free(lf->twin[0]);
    sd__line_frames_free(lf->twin[1]);
    if (lf->x) sd_ctx_dealloc(ctx, lf->x, lf->nx * sizeof *lf->x);
    if (lf->mom) sd_ctx_dealloc(ctx, lf->mom, lf->nmom * sizeof *lf->mom);
    if (lf->m.frames.v && !lf->shared) sd_ctx_dealloc(ctx, lf->m.frames.v, lf->m.frames.cap * sizeof *lf->m.frames.v);
    if (lf->m.bodies.v) sd_ctx_dealloc(ctx, lf->m.bodies.v, lf->m.bodies.cap * sizeof *lf->m.bodies.v);
    sd_ctx_dealloc(ctx, lf, sizeof *lf);
}

sd_model *sd__line_frames(sd_model *m)
{
    sd_ctx *ctx = m->ctx;
    size_t nf = m->frames.n, i, k, used = 0;
    lfmodel *lf;
    lfctx c;
    if (!numeric_model(m) || sd_ctx_status(ctx) != SD_OK) return NULL;
    lf = sd_ctx_alloc(ctx, sizeof *lf);
    if (!lf) return NULL;
    lf->m = *m;
    lf->mom = NULL, lf->nmom = 0;
    lf->twin[0] = lf->twin[1] = NULL;
    lf->shared = 0;
    /* a joint becomes at most six constant transforms and itself */
    lf->nx = 1;
    for (i = 0; i < nf; i++) lf->nx += 7 * m->frames.v[i].n;
    lf->x = sd_ctx_alloc(ctx, lf->nx * sizeof *lf->x);
    lf->m.frames.cap = nf ? nf : 1;
    lf->m.bodies.cap = m->bodies.n ? m->bodies.n : 1;
    lf->m.frames.v = sd_ctx_alloc(ctx, lf->m.frames.cap * sizeof *lf->m.frames.v);
    lf->m.bodies.v = sd_ctx_alloc(ctx, lf->m.bodies.cap * sizeof *lf->m.bodies.v);
    c.m = m, c.ctx = ctx;
    c.fend = sd_ctx_alloc(ctx, (nf ? nf : 1) * sizeof *c.fend);
    if (c.fend && lf->x && lf->m.frames.v && lf->m.bodies.v) {
        for (i = 0; i < nf; i++) {
            const sd__frame *f = &m->frames.v[i];
            sd__frame *g = &lf->m.frames.v[i];
            rigid t;
            *g = *f;
            g->n = 0;
            g->x = lf->x + used;
            if (f->parent >= 0) t = c.fend[f->parent];
            else rigid_id(&t);
            for (k = 0; k < f->n; k++) {
                if (xcoord(m, &f->x[k]) >= 0) joint(&c, i, k, &t, g->x, &g->n);
                else compose_const(ctx, &t, &f->x[k]);
            }
            used += g->n;
            c.fend[i] = t;
        }
        for (i = 0; i < m->bodies.n; i++) {
            lf->m.bodies.v[i] = m->bodies.v[i];
            move_body(ctx, &c.fend[m->bodies.v[i].frame], &lf->m.bodies.v[i]);
        }
    } else if (sd_ctx_status(ctx) == SD_OK) {
        sd_ctx_error(ctx, SD_ENOMEM, "out of memory");
    }
    if (c.fend) sd_ctx_dealloc(ctx, c.fend, (nf ? nf : 1) * sizeof *c.fend);
    if (sd_ctx_status(ctx) != SD_OK) {
        sd__line_frames_free(&lf->m);
        return NULL;
    }
    return &lf->m;
}

/*
 * Regrouping (Khalil & Dombre, "Modeling, identification and control of
 * robots", ch. 9; Gautier & Khalil 1990).  On these frames joint j is Rz or
 * Tz at the end of its frame.  For a rotation, the part of what frame j
 * carries that is symmetric about z, S = {m, (0, 0, MZ), diag(YY, YY, 0)}
 * about the origin, has S s = 0 for the joint's motion s and does not change
 * under the rotation: it moves with the parent as well as with the link, so
 * it is carried over to the parent frame's end (through the constant
 * transforms between), and the link keeps R = {0, (MX, MY, 0),
 * [[XX - YY, XY, XZ], [XY, 0, YZ], [XZ, YZ, ZZ]]}.  For a translation, the
 * rotational part {0, 0, Ibar} is S (a translation moves neither it nor its
 * parent's rotation).  From the leaves to the base: what reaches the world
 * never moves and is dropped, and the first moving joint keeps only what
 * its torque sees (ZZ, and MX, MY where gravity is not along its axis, for a
 * rotation; the mass for a translation).  M, C, G and tau are unchanged (U
 * and the momenta are not: only the recursions over moments take these
 * bodies), with the masses zero and a third of the inertia numbers gone.
 * The sums cancel (a link's first moment against its children's masses
 * times its length), so each number carries a bound on its error
 * (lfx), and what is within it of 0 is the exact zero it is in the design.
 */

/* An inertia about a frame origin, each number with its error bound. */
typedef struct lfin {
    lfx m, h[3], I[9];
} lfin;

static void in_add(lfin *a, const lfin *b)
{
    int k;
    a->m = lx_add(a->m, b->m);
    for (k = 0; k < 3; k++) a->h[k] = lx_add(a->h[k], b->h[k]);
    for (k = 0; k < 9; k++) a->I[k] = lx_add(a->I[k], b->I[k]);
}

/* sum_k a[k * sa] b[k * sb], k < 3 */
static lfx lx_dot(const lfx *a, int sa, const lfx *b, int sb)
{
    lfx s = lx_mul(a[0], b[0]);
    s = lx_add(s, lx_mul(a[sa], b[sb]));
    return lx_add(s, lx_mul(a[2 * sa], b[2 * sb]));
}

/* J from the child side of the constant transform x to its parent side:
 * h' = L h, I' = L I L^T through a rotation, and through a translation r
 * h' = h + m r, I' = I + 2 (h.r) 1 - (h r^T + r h^T) + m (|r|^2 1 - r r^T)
 * (spatial.c's formulas, on numbers). */
static void in_through(sd_ctx *ctx, const sd_xform *x, lfin *J)
{
    long double u[3], R[9];
    lfx a = num_x(ctx, x->amount), L[9], t[9], h[3], r[3], hr, rr, two = {2, 0};
    int i, k;
    xaxis(ctx, x, u);
    if (sd__xform_is_rotation(x)) {
        int kind = x->kind == SD_ROT_AXIS ? 3 : (int)x->kind - (int)SD_ROT_X, q;
        /* sincos_exact's right angles are exact; cosl and sinl to an ulp,
         * Rodrigues' sums and the angle's own error on top */
        long double e = right_angle(a.v, &q) ? 0 : 8 * LF_U + a.e + (kind == 3 ? 8 * DBL_EPSILON : 0);
        rot(kind, u, a.v, R);
        for (k = 0; k < 9; k++) L[k].v = R[k], L[k].e = R[k] == 0 && e == 0 ? 0 : e;
        for (i = 0; i < 3; i++) h[i] = lx_dot(L + 3 * i, 1, J->h, 1);
        memcpy(J->h, h, sizeof h);
        for (i = 0; i < 3; i++)
            for (k = 0; k < 3; k++) t[3 * i + k] = lx_dot(L + 3 * i, 1, J->I + k, 3);
        for (i = 0; i < 3; i++)
            for (k = 0; k < 3; k++) J->I[3 * i + k] = lx_dot(t + 3 * i, 1, L + 3 * k, 1);
        return;
    }
    for (k = 0; k < 3; k++) r[k] = u[k] == 0 ? LX_ZERO : u[k] == 1 ? a : lx_mul(a, (lfx){u[k], 8 * DBL_EPSILON});
    hr = lx_dot(J->h, 1, r, 1);
    rr = lx_dot(r, 1, r, 1);
    for (i = 0; i < 3; i++)
        for (k = 0; k < 3; k++) {
            lfx d = lx_add(lx_mul(J->h[i], r[k]), lx_mul(r[i], J->h[k]));
            d = lx_add(d, lx_mul(J->m, lx_mul(r[i], r[k])));
            if (i == k) d = lx_sub(d, lx_add(lx_mul(two, hr), lx_mul(J->m, rr)));
            J->I[3 * i + k] = lx_sub(J->I[3 * i + k], d);
        }
    for (k = 0; k < 3; k++) J->h[k] = lx_add(J->h[k], lx_mul(J->m, r[k]));
}

/* A body's inertia about its frame origin: h = m c, I = Ic + m (|c|^2 1 - c c^T). */
static void in_body(sd_ctx *ctx, const sd__body *b, lfin *J)
{
    lfx c[3], cc;
    int k;
    J->m = num_x(ctx, b->mass);
    for (k = 0; k < 3; k++) c[k] = num_x(ctx, b->com[k]), J->h[k] = lx_mul(J->m, c[k]);
    cc = lx_dot(c, 1, c, 1);
    for (k = 0; k < 9; k++) {
        lfx d = lx_mul(c[k / 3], c[k % 3]);
        if (k % 4 == 0) d = lx_sub(cc, d);
        else d = lx_neg(d);
        J->I[k] = lx_add(num_x(ctx, b->inertia[k]), lx_mul(J->m, d));
    }
}

/* The joint a regrouping passes: the last transform of frame f if it is
 * the frame's only moving one, a rotation about or translation along z;
 * else NULL (the frame keeps all it carries). */
static const sd_xform *end_joint(const sd_model *m, const sd__frame *f)
{
    size_t k;
    if (f->n == 0 || (f->x[f->n - 1].kind != SD_ROT_Z && f->x[f->n - 1].kind != SD_TRANS_Z)) return NULL;
    for (k = 0; k < f->n; k++)
        if ((xcoord(m, &f->x[k]) >= 0) != (k == f->n - 1)) return NULL;
    return &f->x[f->n - 1];
}

/* 1 if gravity has a component across z at the parent side of frame fi's
 * joint, whose ancestors do not move (or if gravity is not a number). */
static int gravity_across(const sd_model *m, size_t fi)
{
    long double g[3], R[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, u[3], a, L[9], T[9];
    int i, k;
    for (k = 0; k < 3; k++) {
        g[k] = 0;
        if (m->gravity[k] && !num(m->ctx, m->gravity[k], &g[k])) return 1;
    }
    /* R: world = R (the joint's parent side), composed from the world down */
    for (; (int)fi >= 0; fi = (size_t)m->frames.v[fi].parent) {
        const sd__frame *f = &m->frames.v[fi];
        for (i = (int)f->n; i-- > 0;) {
            if (!sd__xform_is_rotation(&f->x[i]) || xcoord(m, &f->x[i]) >= 0) continue;
            a = 0;
            num(m->ctx, f->x[i].amount, &a);
            xaxis(m->ctx, &f->x[i], u);
            rot(f->x[i].kind == SD_ROT_AXIS ? 3 : (int)f->x[i].kind - (int)SD_ROT_X, u, a, L);
            mat_mul(L, 0, R, T);
            memcpy(R, T, sizeof T);
        }
        if (f->parent < 0) break;
    }
    mat_vec(R, 1, g, g);
    return fabsl(g[0]) + fabsl(g[1]) > 1e-12 * (fabsl(g[0]) + fabsl(g[1]) + fabsl(g[2]));
}

/* 1 if frame i moves: a coordinate in it or towards the base. */
static int frame_moves(const sd_model *m, size_t i)
{
    size_t k;
    for (;;) {
        const sd__frame *f = &m->frames.v[i];
        for (k = 0; k < f->n; k++)
            if (xcoord(m, &f->x[k]) >= 0) return 1;
        if (f->parent < 0) return 0;
        i = (size_t)f->parent;
    }
}

/* Frame i keeps R of what it carries, J (in its end coordinates); S passes
 * to its parent's end, into carry[parent]. */
static void regroup_frame(const sd_model *m, size_t i, int second, lfin *J, lfin *carry)
{
    const sd__frame *f = &m->frames.v[i];
    const sd_xform *x = end_joint(m, f);
    lfin S;
    size_t k;
    int first = f->parent < 0 || !frame_moves(m, (size_t)f->parent);
    memset(&S, 0, sizeof S);
    for (k = 0; k < f->n && !x; k++)
        if (xcoord(m, &f->x[k]) >= 0) return; /* a joint, but not one at the end */
    if (!x) {
        S = *J; /* fixed to the parent (or to the world: dropped) */
        memset(J, 0, sizeof *J);
    } else if (x->kind == SD_ROT_Z) {
        /* diag(a, a, 0): a = YY zeroes Ibar_yy, a = (XX + YY - ZZ)/2 the
         * second moment int z^2 dm */
        lfx a = second ? lx_half(lx_sub(lx_add(J->I[0], J->I[4]), J->I[8])) : J->I[4];
        S.m = J->m, S.h[2] = J->h[2], S.I[0] = S.I[4] = a;
        J->m = J->h[2] = LX_ZERO, J->I[0] = lx_sub(J->I[0], a), J->I[4] = lx_sub(J->I[4], a);
        if (!second) J->I[4] = LX_ZERO;
        if (first) {
            /* only ZZ counts: diag(0, ZZ, ZZ) is int x^2 dm = ZZ alone */
            lfx zz = J->I[8];
            int across = gravity_across(m, i);
            for (k = 0; k < 9; k++) J->I[k] = LX_ZERO;
            J->I[8] = zz;
            if (second) J->I[4] = zz;
            if (!across) J->h[0] = J->h[1] = LX_ZERO;
        }
    } else {
        memcpy(S.I, J->I, sizeof S.I);
        for (k = 0; k < 9; k++) J->I[k] = LX_ZERO;
        if (first) J->h[0] = J->h[1] = J->h[2] = LX_ZERO;
    }
    if (f->parent < 0) return;
    for (k = x ? f->n - 1 : f->n; k-- > 0;) in_through(m->ctx, &f->x[k], &S);
    in_add(&carry[f->parent], &S);
}

/* tw's bodies: those of m regrouped, into arrays of tw's own. */
static void regroup(const sd_model *m, int second, lfmodel *tw)
{
    sd_ctx *ctx = m->ctx;
    size_t nf = m->frames.n, i, k, nb = 0;
    const size_t cap = nf ? nf : 1; /* never a zero-size allocation */
    lfin *J = sd_ctx_alloc(ctx, cap * sizeof *J);
    sd__body *bodies = tw->m.bodies.v = sd_ctx_alloc(ctx, cap * sizeof *bodies);
    sd_expr **mom = tw->mom = sd_ctx_alloc(ctx, SD__MOMENTS * cap * sizeof *mom), *zero = sd_expr_int(ctx, 0);
    tw->m.bodies.n = 0, tw->m.bodies.cap = cap;
    tw->nmom = SD__MOMENTS * cap;
    if (!J || !bodies || !mom || !zero) {
        if (sd_ctx_status(ctx) == SD_OK) sd_ctx_error(ctx, SD_ENOMEM, "out of memory");
        if (J) sd_ctx_dealloc(ctx, J, cap * sizeof *J);
        return;
    }
    memset(J, 0, cap * sizeof *J); /* all LX_ZERO */
    for (i = 0; i < m->bodies.n; i++) {
        lfin b;
        in_body(ctx, &m->bodies.v[i], &b);
        in_add(&J[m->bodies.v[i].frame], &b);
    }
    /* children have larger indices than their parents */
    for (i = nf; i-- > 0;) regroup_frame(m, i, second, &J[i], J);
    for (i = 0; i < nf; i++) {
        sd__body *b = &bodies[nb];
        lfx half_tr = lx_half(lx_add(lx_add(J[i].I[0], J[i].I[4]), J[i].I[8]));
        int any;
        memset(b, 0, sizeof *b);
        b->name = m->frames.v[i].name;
        b->frame = (int)i;
        b->mass = lf_number(ctx, J[i].m);
        for (k = 0; k < 3; k++) b->com[k] = zero;
        for (k = 0; k < 9; k++) b->inertia[k] = zero;
        b->moments = mom + SD__MOMENTS * nb;
        for (k = 0; k < 3; k++) b->moments[k] = lf_number(ctx, J[i].h[k]);
        /* symmetric to the last bit, as move_body leaves it */
        for (k = 0; k < 9; k++) {
            size_t up = k / 3 <= k % 3 ? k : (k % 3) * 3 + k / 3;
            lfx Phi = lx_neg(J[i].I[up]);
            if (k % 4 == 0) Phi = lx_add(half_tr, Phi);
            b->moments[3 + k] = lf_number(ctx, J[i].I[up]);
            b->moments[12 + k] = lf_number(ctx, Phi);
        }
        /* a frame whose every number is a zero of the design carries nothing */
        any = b->mass && !sd_expr_is_zero(b->mass);
        for (k = 0; k < 12; k++) any |= b->moments[k] && !sd_expr_is_zero(b->moments[k]);
        if (any || sd_ctx_status(ctx) != SD_OK) nb++;
    }
    tw->m.bodies.n = nb;
    sd_ctx_dealloc(ctx, J, cap * sizeof *J);
}

sd_model *sd__regrouped(sd_model *m, int second)
{
    lfmodel *lf = (lfmodel *)m, *tw;
    sd_ctx *ctx;
    if (!lf) return NULL;
    second = second != 0;
    if (lf->twin[second]) return lf->twin[second];
    ctx = lf->m.ctx;
    if (sd_ctx_status(ctx) != SD_OK || (tw = sd_ctx_alloc(ctx, sizeof *tw)) == NULL) return NULL;
    memset(tw, 0, sizeof *tw);
    tw->m = lf->m;
    tw->shared = 1;
    regroup(&lf->m, second, tw);
    if (sd_ctx_status(ctx) != SD_OK) {
        sd__line_frames_free(&tw->m);
        return NULL;
    }
    return lf->twin[second] = &tw->m;
}
