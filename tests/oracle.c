/*
 * tests/oracle.c -- see oracle.h.  Spatial vectors are [angular; linear]
 * (Featherstone's Plücker coordinates); a transform from frame A to frame B
 * is stored as (E, r): E rotates A coordinates into B coordinates, r is B's
 * origin in A coordinates.
 */
#include "oracle.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "import/xml.h"

/* ---- 3-vectors and poses ------------------------------------------------ */

static void cross3(const double a[3], const double b[3], double o[3])
{
    double t[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    memcpy(o, t, sizeof t);
}

static void mat3_vec(const double M[9], const double v[3], double o[3])
{
    double t[3];
    for (int i = 0; i < 3; i++) t[i] = M[3 * i] * v[0] + M[3 * i + 1] * v[1] + M[3 * i + 2] * v[2];
    memcpy(o, t, sizeof t);
}

static void mat3t_vec(const double M[9], const double v[3], double o[3])
{
    double t[3];
    for (int i = 0; i < 3; i++) t[i] = M[i] * v[0] + M[3 + i] * v[1] + M[6 + i] * v[2];
    memcpy(o, t, sizeof t);
}

static void mat3_mul(const double A[9], const double B[9], double O[9])
{
    double t[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            t[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] + A[3 * i + 2] * B[6 + j];
    memcpy(O, t, sizeof t);
}

void or_pose_identity(or_pose *t)
{
    memset(t, 0, sizeof *t);
    t->R[0] = t->R[4] = t->R[8] = 1;
}

void or_pose_mul(const or_pose *a, const or_pose *b, or_pose *out)
{
    or_pose t;
    double rp[3];
    mat3_mul(a->R, b->R, t.R);
    mat3_vec(a->R, b->p, rp);
    for (int i = 0; i < 3; i++) t.p[i] = a->p[i] + rp[i];
    *out = t;
}

void or_pose_then(or_pose *t, const or_pose *b) { or_pose_mul(t, b, t); }

/* Rodrigues: R = c I + s [k]x + (1 - c) k k^T */
void or_pose_rot(or_pose *t, const double k[3], double angle)
{
    double c = cos(angle), s = sin(angle), v = 1 - c;
    memset(t, 0, sizeof *t);
    t->R[0] = c + k[0] * k[0] * v;
    t->R[1] = k[0] * k[1] * v - k[2] * s;
    t->R[2] = k[0] * k[2] * v + k[1] * s;
    t->R[3] = k[1] * k[0] * v + k[2] * s;
    t->R[4] = c + k[1] * k[1] * v;
    t->R[5] = k[1] * k[2] * v - k[0] * s;
    t->R[6] = k[2] * k[0] * v - k[1] * s;
    t->R[7] = k[2] * k[1] * v + k[0] * s;
    t->R[8] = c + k[2] * k[2] * v;
}

void or_pose_rotx(or_pose *t, double a) { or_pose_rot(t, (const double[3]){1, 0, 0}, a); }
void or_pose_roty(or_pose *t, double a) { or_pose_rot(t, (const double[3]){0, 1, 0}, a); }
void or_pose_rotz(or_pose *t, double a) { or_pose_rot(t, (const double[3]){0, 0, 1}, a); }

void or_pose_trans(or_pose *t, double x, double y, double z)
{
    or_pose_identity(t);
    t->p[0] = x, t->p[1] = y, t->p[2] = z;
}

void or_robot_init(or_robot *r)
{
    memset(r, 0, sizeof *r);
    r->g[2] = -9.81;
}

int or_robot_add(or_robot *r, const or_body *b)
{
    if (r->nb >= OR_MAX) return -1;
    r->b[r->nb] = *b;
    return (int)r->nb++;
}

int or_robot_add_dh(or_robot *r, int parent, int modified, int prismatic, int coord, double a,
                    double alpha, double d, double theta, double offset, double mass,
                    const double com[3], const double I[9])
{
    or_body b;
    or_pose t;
    memset(&b, 0, sizeof b);
    b.parent = parent;
    b.type = prismatic ? OR_PRISMATIC : OR_REVOLUTE;
    b.coord = coord;
    b.mult = 1;
    b.offset = 0;
    b.axis[2] = 1;
    or_pose_identity(&b.pre);
    or_pose_identity(&b.post);
    if (modified) {
        or_pose_rotx(&t, alpha), or_pose_then(&b.pre, &t);
        or_pose_trans(&t, a, 0, 0), or_pose_then(&b.pre, &t);
    }
    if (prismatic) {
        or_pose_rotz(&t, theta), or_pose_then(&b.pre, &t);
        or_pose_trans(&t, 0, 0, offset), or_pose_then(&b.pre, &t);
    } else {
        or_pose_rotz(&t, offset), or_pose_then(&b.pre, &t);
        or_pose_trans(&t, 0, 0, d), or_pose_then(&b.post, &t);
    }
    if (!modified) {
        or_pose_trans(&t, a, 0, 0), or_pose_then(&b.post, &t);
        or_pose_rotx(&t, alpha), or_pose_then(&b.post, &t);
    }
    b.mass = mass;
    memcpy(b.com, com, sizeof b.com);
    memcpy(b.I, I, sizeof b.I);
    if (coord >= 0 && (size_t)coord >= r->ncoords) r->ncoords = (size_t)coord + 1;
    snprintf(b.name, sizeof b.name, "link%zu", r->nb + 1);
    return or_robot_add(r, &b);
}

/* ---- spatial algebra ----------------------------------------------------- */

typedef struct xf {
    double E[9], r[3];
} xf;

static void xf_from_pose(const or_pose *t, xf *x)
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) x->E[3 * i + j] = t->R[3 * j + i];
    memcpy(x->r, t->p, sizeof x->r);
}

/* X m: w' = E w, v' = E (v - r x w) */
static void xf_motion(const xf *x, const double m[6], double o[6])
{
    double rw[3], d[3];
    cross3(x->r, m, rw);
    for (int i = 0; i < 3; i++) d[i] = m[3 + i] - rw[i];
    mat3_vec(x->E, m, o);
    mat3_vec(x->E, d, o + 3);
}

/* X^T f (force from B coordinates back to A): f_A = E^T f, n_A = E^T n + r x f_A */
static void xf_force_back(const xf *x, const double f[6], double o[6])
{
    double n[3], fl[3], rf[3];
    mat3t_vec(x->E, f, n);
    mat3t_vec(x->E, f + 3, fl);
    cross3(x->r, fl, rf);
    for (int i = 0; i < 3; i++) o[i] = n[i] + rf[i], o[3 + i] = fl[i];
}

static void crossm(const double v[6], const double u[6], double o[6])
{
    double a[3], b[3], c[3];
    cross3(v, u, a);
    cross3(v, u + 3, b);
    cross3(v + 3, u, c);
    for (int i = 0; i < 3; i++) o[i] = a[i], o[3 + i] = b[i] + c[i];
}

static void crossf(const double v[6], const double f[6], double o[6])
{
    double a[3], b[3], c[3];
    cross3(v, f, a);
    cross3(v + 3, f + 3, b);
    cross3(v, f + 3, c);
    for (int i = 0; i < 3; i++) o[i] = a[i] + b[i], o[3 + i] = c[i];
}

/* I v with h = m (v + w x c), n = Ic w + c x h */
static void inertia_apply(const or_body *b, const double v[6], double o[6])
{
    double wc[3], h[3], Iw[3], ch[3];
    cross3(v, b->com, wc);
    for (int i = 0; i < 3; i++) h[i] = b->mass * (v[3 + i] + wc[i]);
    mat3_vec(b->I, v, Iw);
    cross3(b->com, h, ch);
    for (int i = 0; i < 3; i++) o[i] = Iw[i] + ch[i], o[3 + i] = h[i];
}

static double joint_value(const or_body *b, const double *q)
{
    return b->coord >= 0 ? b->mult * q[b->coord] + b->offset : 0.0;
}

/* Pose of body b in its parent's frame: pre * motion(q) * post. */
static void body_pose(const or_body *b, const double *q, or_pose *t)
{
    or_pose m;
    double qv = joint_value(b, q);
    if (b->type == OR_REVOLUTE) or_pose_rot(&m, b->axis, qv);
    else if (b->type == OR_PRISMATIC)
        or_pose_trans(&m, b->axis[0] * qv, b->axis[1] * qv, b->axis[2] * qv);
    else or_pose_identity(&m);
    or_pose_mul(&b->pre, &m, t);
    or_pose_then(t, &b->post);
}

void or_fk(const or_robot *r, const double *q, or_pose *world)
{
    for (size_t i = 0; i < r->nb; i++) {
        or_pose t;
        body_pose(&r->b[i], q, &t);
        if (r->b[i].parent >= 0) or_pose_mul(&world[r->b[i].parent], &t, &world[i]);
        else world[i] = t;
    }
}

/* Body transform from the parent and motion subspace S in body coordinates. */
static void body_xf(const or_body *b, const double *q, xf *x, double S[6])
{
    or_pose t;
    xf post;
    body_pose(b, q, &t);
    xf_from_pose(&t, x);
    /* the joint's motion [a; 0] or [0; a] in the frame after the motion,
     * carried through `post` into body coordinates */
    xf_from_pose(&b->post, &post);
    {
        double sj[6] = {0};
        if (b->type == OR_REVOLUTE) memcpy(sj, b->axis, 3 * sizeof(double));
        else if (b->type == OR_PRISMATIC) memcpy(sj + 3, b->axis, 3 * sizeof(double));
        xf_motion(&post, sj, S);
    }
}

static double dot6(const double a[6], const double b[6])
{
    double s = 0;
    for (int i = 0; i < 6; i++) s += a[i] * b[i];
    return s;
}

void or_rnea(const or_robot *r, const double *q, const double *qd, const double *qdd,
             int with_gravity, double *tau)
{
    xf X[OR_MAX];
    double S[OR_MAX][6], v[OR_MAX][6], a[OR_MAX][6], f[OR_MAX][6];
    double a0[6] = {0};
    size_t i;
    if (with_gravity)
        for (int k = 0; k < 3; k++) a0[3 + k] = -r->g[k]; /* the base accelerates up */
    for (i = 0; i < r->ncoords; i++) tau[i] = 0;
    for (i = 0; i < r->nb; i++) {
        const or_body *b = &r->b[i];
        double vj[6], tmp[6], c[6], Iv[6], Ia[6];
        double qdj = b->coord >= 0 ? b->mult * qd[b->coord] : 0;
        double qddj = b->coord >= 0 ? b->mult * qdd[b->coord] : 0;
        static const double zero6[6] = {0};
        body_xf(b, q, &X[i], S[i]);
        for (int k = 0; k < 6; k++) vj[k] = S[i][k] * qdj;
        xf_motion(&X[i], b->parent >= 0 ? v[b->parent] : zero6, tmp);
        for (int k = 0; k < 6; k++) v[i][k] = tmp[k] + vj[k];
        xf_motion(&X[i], b->parent >= 0 ? a[b->parent] : a0, tmp);
        crossm(v[i], vj, c);
        for (int k = 0; k < 6; k++) a[i][k] = tmp[k] + S[i][k] * qddj + c[k];
        inertia_apply(b, a[i], Ia);
        inertia_apply(b, v[i], Iv);
        crossf(v[i], Iv, c);
        for (int k = 0; k < 6; k++) f[i][k] = Ia[k] + c[k];
    }
    for (i = r->nb; i-- > 0;) {
        const or_body *b = &r->b[i];
        if (b->coord >= 0) tau[b->coord] += b->mult * dot6(S[i], f[i]);
        if (b->parent >= 0) {
            double fp[6];
            xf_force_back(&X[i], f[i], fp);
            for (int k = 0; k < 6; k++) f[b->parent][k] += fp[k];
        }
    }
    /* motors: T gains 1/2 Im kr^2 qd^2, hence tau gains Im kr^2 qdd (as in
     * the CRBA below) */
    for (i = 0; i < r->ncoords; i++) tau[i] += r->motor[i] * qdd[i];
}

/* ---- CRBA with explicit 6x6 matrices ------------------------------------ */

static void skew(const double v[3], double S[9])
{
    S[0] = 0, S[1] = -v[2], S[2] = v[1];
    S[3] = v[2], S[4] = 0, S[5] = -v[0];
    S[6] = -v[1], S[7] = v[0], S[8] = 0;
}

/* Featherstone (2.63): I = [Ic + m cx cx^T, m cx; m cx^T, m 1] */
static void spatial_inertia(const or_body *b, double I[36])
{
    double cx[9], cc[9];
    skew(b->com, cx);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            double s = 0;
            for (int k = 0; k < 3; k++) s += cx[3 * i + k] * cx[3 * j + k];
            cc[3 * i + j] = s;
        }
    memset(I, 0, 36 * sizeof(double));
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            I[6 * i + j] = b->I[3 * i + j] + b->mass * cc[3 * i + j];
            I[6 * i + 3 + j] = b->mass * cx[3 * i + j];
            I[6 * (3 + i) + j] = b->mass * cx[3 * j + i];
        }
    for (int i = 0; i < 3; i++) I[6 * (3 + i) + 3 + i] = b->mass;
}

/* X = [E 0; -E rx E] */
static void xf_matrix(const xf *x, double X[36])
{
    double rx[9], Erx[9];
    skew(x->r, rx);
    mat3_mul(x->E, rx, Erx);
    memset(X, 0, 36 * sizeof(double));
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            X[6 * i + j] = x->E[3 * i + j];
            X[6 * (3 + i) + 3 + j] = x->E[3 * i + j];
            X[6 * (3 + i) + j] = -Erx[3 * i + j];
        }
}

void or_crba(const or_robot *r, const double *q, double *M)
{
    double Ic[OR_MAX][36];
    double X[OR_MAX][36], S[OR_MAX][6];
    xf x;
    size_t i, n = r->ncoords;
    for (i = 0; i < n * n; i++) M[i] = 0;
    for (i = 0; i < r->nb; i++) {
        body_xf(&r->b[i], q, &x, S[i]);
        xf_matrix(&x, X[i]);
        spatial_inertia(&r->b[i], Ic[i]);
    }
    for (i = r->nb; i-- > 0;) {
        int p = r->b[i].parent;
        if (p >= 0) { /* Ic_p += X^T Ic_i X */
            double T[36];
            for (int a = 0; a < 6; a++)
                for (int b = 0; b < 6; b++) {
                    double s = 0;
                    for (int k = 0; k < 6; k++) s += Ic[i][6 * a + k] * X[i][6 * k + b];
                    T[6 * a + b] = s;
                }
            for (int a = 0; a < 6; a++)
                for (int b = 0; b < 6; b++) {
                    double s = 0;
                    for (int k = 0; k < 6; k++) s += X[i][6 * k + a] * T[6 * k + b];
                    Ic[p][6 * a + b] += s;
                }
        }
    }
    for (i = 0; i < r->nb; i++) {
        const or_body *bi = &r->b[i];
        double F[6];
        int j = (int)i;
        if (bi->coord < 0) continue;
        for (int a = 0; a < 6; a++) {
            double s = 0;
            for (int k = 0; k < 6; k++) s += Ic[i][6 * a + k] * S[i][k];
            F[a] = s;
        }
        M[bi->coord * n + bi->coord] += bi->mult * bi->mult * dot6(S[i], F);
        while (r->b[j].parent >= 0) {
            double G[6];
            for (int a = 0; a < 6; a++) {
                double s = 0;
                for (int k = 0; k < 6; k++) s += X[j][6 * k + a] * F[k];
                G[a] = s;
            }
            memcpy(F, G, sizeof F);
            j = r->b[j].parent;
            if (r->b[j].coord >= 0) {
                double h = bi->mult * r->b[j].mult * dot6(F, S[j]);
                M[bi->coord * n + r->b[j].coord] += h;
                M[r->b[j].coord * n + bi->coord] += h;
            }
        }
    }
    for (i = 0; i < n; i++) M[i * n + i] += r->motor[i];
}

void or_friction(const or_robot *r, const double *qd, double *D)
{
    size_t i;
    for (i = 0; i < r->ncoords; i++) D[i] = 0;
    for (i = 0; i < r->nb; i++) {
        const or_body *b = &r->b[i];
        double v;
        if (b->coord < 0) continue;
        v = b->mult * qd[b->coord];
        D[b->coord] += b->mult * (b->damping * v + b->friction * (v > 0 ? 1 : v < 0 ? -1 : 0));
    }
}

/* ---- URDF ---------------------------------------------------------------- */

static int nums(const sd__xml_doc *d, size_t e, const char *name, int n, double *out,
                const double *def)
{
    const sd__xml_attr *a = e == SD_XML_NONE ? NULL : sd__xml_attr_get(d, e, name);
    const char *s;
    char *end;
    for (int k = 0; k < n; k++) out[k] = def ? def[k] : 0;
    if (!a) return 0;
    s = a->value;
    for (int k = 0; k < n; k++) {
        out[k] = strtod(s, &end);
        if (end == s) return -1;
        s = end;
    }
    return 0;
}

/* origin xyz rpy: Trans(xyz) Rz(y) Ry(p) Rx(r) */
static void origin_pose(const sd__xml_doc *d, size_t oe, or_pose *t)
{
    double xyz[3], rpy[3];
    or_pose m;
    nums(d, oe, "xyz", 3, xyz, NULL);
    nums(d, oe, "rpy", 3, rpy, NULL);
    or_pose_trans(t, xyz[0], xyz[1], xyz[2]);
    or_pose_rotz(&m, rpy[2]), or_pose_then(t, &m);
    or_pose_roty(&m, rpy[1]), or_pose_then(t, &m);
    or_pose_rotx(&m, rpy[0]), or_pose_then(t, &m);
}

static const char *attr_str(const sd__xml_doc *d, size_t e, const char *name)
{
    const sd__xml_attr *a = e == SD_XML_NONE ? NULL : sd__xml_attr_get(d, e, name);
    return a ? a->value : "";
}

int or_robot_from_urdf(or_robot *r, const char *text, size_t len, char *err, size_t errlen)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd__xml_doc d;
    size_t links[OR_MAX], joints[OR_MAX], nl = 0, nj = 0, i, k;
    int link_body[OR_MAX], joint_body[OR_MAX], joint_coord[OR_MAX], placed = 0;
    size_t root = SD_XML_NONE;
    or_robot_init(r);
    if (sd__xml_parse(ctx, "urdf", text, len, &d) != SD_OK) {
        snprintf(err, errlen, "%s", sd_ctx_errmsg(ctx));
        sd_ctx_free(ctx);
        return -1;
    }
    for (size_t e = sd__xml_child(&d, 0, NULL); e != SD_XML_NONE; e = sd__xml_next(&d, e, NULL)) {
        int is_link = strcmp(d.elems[e].name, "link") == 0, is_joint = strcmp(d.elems[e].name, "joint") == 0;
        /* a robot over the limit is refused, not cut short: its last
         * links missing, every comparison failed as a wrong header */
        if ((is_link && nl == OR_MAX) || (is_joint && nj == OR_MAX)) {
            snprintf(err, errlen, "more than %d links or joints", OR_MAX);
            sd__xml_free(&d);
            sd_ctx_free(ctx);
            return -1;
        }
        if (is_link) links[nl++] = e;
        if (is_joint) joints[nj++] = e;
    }
    /* coordinates: moving joints without <mimic>, in file order */
    for (i = 0; i < nj; i++) {
        const char *t = attr_str(&d, joints[i], "type");
        joint_coord[i] = -1;
        joint_body[i] = -1;
        if (strcmp(t, "fixed") != 0 && sd__xml_child(&d, joints[i], "mimic") == SD_XML_NONE) {
            joint_coord[i] = (int)r->ncoords;
            snprintf(r->coord_name[r->ncoords], sizeof r->coord_name[0], "%s",
                     attr_str(&d, joints[i], "name"));
            r->ncoords++;
        }
    }
    for (i = 0; i < nl; i++) {
        int is_child = 0;
        link_body[i] = -2; /* not placed */
        for (k = 0; k < nj; k++)
            if (strcmp(attr_str(&d, sd__xml_child(&d, joints[k], "child"), "link"),
                       attr_str(&d, links[i], "name")) == 0)
                is_child = 1;
        if (!is_child) root = i, link_body[i] = -1;
    }
    if (root == SD_XML_NONE) {
        snprintf(err, errlen, "no root");
        goto fail;
    }
    /* bodies parent before child: place joints whose parent is placed */
    for (int progress = 1; progress;) {
        progress = 0;
        for (k = 0; k < nj; k++) {
            size_t pl = SD_XML_NONE, cl = SD_XML_NONE, oe, ae, ie, de;
            const char *pn = attr_str(&d, sd__xml_child(&d, joints[k], "parent"), "link");
            const char *cn = attr_str(&d, sd__xml_child(&d, joints[k], "child"), "link");
            const char *t = attr_str(&d, joints[k], "type");
            or_body b;
            double ax[3], nn, mass = 0;
            if (joint_body[k] >= 0) continue;
            for (i = 0; i < nl; i++) {
                if (strcmp(attr_str(&d, links[i], "name"), pn) == 0) pl = i;
                if (strcmp(attr_str(&d, links[i], "name"), cn) == 0) cl = i;
            }
            if (pl == SD_XML_NONE || cl == SD_XML_NONE || link_body[pl] == -2) continue;
            memset(&b, 0, sizeof b);
            b.parent = link_body[pl];
            b.type = strcmp(t, "fixed") == 0 ? OR_FIXED
                     : strcmp(t, "prismatic") == 0 ? OR_PRISMATIC
                                                   : OR_REVOLUTE;
            oe = sd__xml_child(&d, joints[k], "origin");
            origin_pose(&d, oe, &b.pre);
            or_pose_identity(&b.post);
            ae = sd__xml_child(&d, joints[k], "axis");
            nums(&d, ae, "xyz", 3, ax, (const double[3]){1, 0, 0});
            nn = sqrt(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]);
            for (i = 0; i < 3; i++) b.axis[i] = nn > 0 ? ax[i] / nn : 0;
            b.coord = b.type == OR_FIXED ? -1 : joint_coord[k];
            b.mult = 1;
            b.offset = 0;
            de = sd__xml_child(&d, joints[k], "dynamics");
            nums(&d, de, "damping", 1, &b.damping, NULL);
            nums(&d, de, "friction", 1, &b.friction, NULL);
            ie = sd__xml_child(&d, links[cl], "inertial");
            if (ie != SD_XML_NONE) nums(&d, sd__xml_child(&d, ie, "mass"), "value", 1, &mass, NULL);
            /* a massless link keeps its rotational inertia */
            if (ie != SD_XML_NONE) {
                double in[6], R[9], T[9], Rt[9];
                or_pose io;
                size_t te = sd__xml_child(&d, ie, "inertia");
                static const char *const names[6] = {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"};
                for (i = 0; i < 6; i++) nums(&d, te, names[i], 1, &in[i], NULL);
                double I[9] = {in[0], in[1], in[2], in[1], in[3], in[4], in[2], in[4], in[5]};
                origin_pose(&d, sd__xml_child(&d, ie, "origin"), &io);
                b.mass = mass;
                memcpy(b.com, io.p, sizeof b.com);
                /* I_link = R I R^T */
                memcpy(R, io.R, sizeof R);
                for (i = 0; i < 3; i++)
                    for (size_t j2 = 0; j2 < 3; j2++) Rt[3 * i + j2] = R[3 * j2 + i];
                mat3_mul(R, I, T);
                mat3_mul(T, Rt, b.I);
            }
            joint_body[k] = or_robot_add(r, &b);
            if (joint_body[k] < 0) {
                snprintf(err, errlen, "too many bodies");
                goto fail;
            }
            snprintf(r->b[joint_body[k]].name, sizeof r->b[0].name, "%s", cn);
            link_body[cl] = joint_body[k];
            placed++;
            progress = 1;
        }
    }
    /* mimics: value = multiplier * master + offset, followed through chains */
    for (int pass = 0; pass < OR_MAX; pass++) {
        for (k = 0; k < nj; k++) {
            size_t me = sd__xml_child(&d, joints[k], "mimic");
            const char *mn;
            double mult = 1, off = 0;
            or_body *b;
            if (me == SD_XML_NONE || joint_body[k] < 0) continue;
            b = &r->b[joint_body[k]];
            if (b->type == OR_FIXED) continue;
            mn = attr_str(&d, me, "joint");
            nums(&d, me, "multiplier", 1, &mult, (const double[1]){1});
            nums(&d, me, "offset", 1, &off, NULL);
            for (i = 0; i < nj; i++) {
                if (strcmp(attr_str(&d, joints[i], "name"), mn) != 0 || joint_body[i] < 0) continue;
                if (r->b[joint_body[i]].coord >= 0) {
                    const or_body *mb = &r->b[joint_body[i]];
                    b->coord = mb->coord;
                    b->mult = mult * mb->mult;
                    b->offset = mult * mb->offset + off;
                }
            }
        }
    }
    (void)placed;
    snprintf(r->root_name, sizeof r->root_name, "%s", attr_str(&d, links[root], "name"));
    sd__xml_free(&d);
    sd_ctx_free(ctx);
    return 0;
fail:
    sd__xml_free(&d);
    sd_ctx_free(ctx);
    return -1;
}

int or_find_body(const or_robot *r, const char *name)
{
    size_t i;
    for (i = 0; i < r->nb; i++)
        if (strcmp(r->b[i].name, name) == 0) return (int)i;
    return r->root_name[0] && strcmp(r->root_name, name) == 0 ? -2 : -1;
}

void or_robot_puma560(or_robot *r)
{
    static const double dh[6][3] = {/* d, a, alpha */
                                    {0, 0, OR_PI / 2},     {0, 0.4318, 0},
                                    {0.15005, 0.0203, -OR_PI / 2}, {0.4318, 0, OR_PI / 2},
                                    {0, 0, -OR_PI / 2},    {0, 0, 0}};
    static const double mass[6] = {0, 17.4, 4.8, 0.82, 0.34, 0.09};
    static const double com[6][3] = {{0, 0, 0},           {-0.3638, 0.006, 0.2275},
                                     {-0.0203, -0.0141, 0.070}, {0, 0.019, 0},
                                     {0, 0, 0},           {0, 0, 0.032}};
    static const double Id[6][3] = {{0, 0.35, 0},        {0.13, 0.524, 0.539},
                                    {0.066, 0.086, 0.0125}, {0.0018, 0.0013, 0.0018},
                                    {0.0003, 0.0004, 0.0003}, {0.00015, 0.00015, 0.00004}};
    int i;
    or_robot_init(r);
    for (i = 0; i < 6; i++) {
        double I[9] = {0};
        I[0] = Id[i][0], I[4] = Id[i][1], I[8] = Id[i][2];
        or_robot_add_dh(r, i - 1, 0, 0, i, dh[i][1], dh[i][2], dh[i][0], 0, 0, mass[i], com[i], I);
        snprintf(r->coord_name[i], sizeof r->coord_name[i], "q%d", i + 1);
    }
}

void or_robot_panda(or_robot *r)
{
    static const double dh[7][3] = {/* a_{i-1}, d_i, alpha_{i-1} */
                                    {0, 0.333, 0},         {0, 0, -OR_PI / 2},
                                    {0, 0.316, OR_PI / 2},   {0.0825, 0, OR_PI / 2},
                                    {-0.0825, 0.384, -OR_PI / 2}, {0, 0, OR_PI / 2},
                                    {0.088, 0, OR_PI / 2}};
    static const double p[7][10] = {
        /* m, com, Ixx, Iyy, Izz, Ixy, Ixz, Iyz */
        {4.970684, 0.003875, 0.002081, -0.04762, 0.70337, 0.70661, 0.009117, -0.000139, 0.006772, 0.019169},
        {0.646926, -0.003141, -0.02872, 0.003495, 0.007962, 0.02811, 0.025995, -0.003925, 0.010254, 0.000704},
        {3.228604, 0.027518, 0.039252, -0.066502, 0.037242, 0.036155, 0.01083, -0.004761, -0.011396, -0.012805},
        {3.587895, -0.05317, 0.104419, 0.027454, 0.025853, 0.019552, 0.028323, 0.007796, -0.001332, 0.008641},
        {1.225946, -0.011953, 0.041065, -0.038437, 0.035549, 0.029474, 0.008627, -0.002117, -0.004037, 0.000229},
        {1.666555, 0.060149, -0.014117, -0.010517, 0.001964, 0.004354, 0.005433, 0.000109, -0.001158, 0.000341},
        {0.735522, 0.010517, -0.004252, 0.061597, 0.012516, 0.010027, 0.004815, -0.000428, -0.001196, -0.000741}};
    int i;
    or_robot_init(r);
    for (i = 0; i < 7; i++) {
        const double *b = p[i];
        double I[9];
        I[0] = b[4], I[1] = b[7], I[2] = b[8];
        I[3] = b[7], I[4] = b[5], I[5] = b[9];
        I[6] = b[8], I[7] = b[9], I[8] = b[6];
        or_robot_add_dh(r, i - 1, 1, 0, i, dh[i][0], dh[i][2], dh[i][1], 0, 0, b[0], b + 1, I);
        snprintf(r->coord_name[i], sizeof r->coord_name[i], "q%d", i + 1);
    }
}
