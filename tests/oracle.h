/*
 * tests/oracle.h -- an independent numeric oracle for rigid-body dynamics.
 *
 * Recursive Newton-Euler inverse dynamics and the composite-rigid-body mass
 * matrix in spatial-vector form, written from Featherstone, "Rigid Body
 * Dynamics Algorithms" (2008), ch. 5 (RNEA, table 5.1) and ch. 6 (CRBA,
 * table 6.2), in plain doubles.  It shares nothing with the library but
 * the XML reader (to read URDF files): the tests compare the symbolic
 * M, C qd, G and tau of sd_model_derive against it.
 *
 * A robot is a tree of bodies, parents before children.  Body i's frame is
 *     parent frame * pre * motion(joint value) * post,
 * motion a rotation about or a translation along the unit `axis` (in the
 * frame after `pre`), nothing for a fixed joint.  The joint value is
 * mult * q[coord] + offset (mult = 1, offset = 0 for an ordinary joint; a
 * URDF mimic joint has its own).  The body has mass, centre of mass com (in
 * body coordinates) and inertia about the com in body axes.
 */
#ifndef SYMDYN_TESTS_ORACLE_H
#define SYMDYN_TESTS_ORACLE_H

#include <stddef.h>

/* links of a robot, the base included: the generated trees of 128 joints */
#define OR_MAX 136

enum { OR_REVOLUTE = 0, OR_PRISMATIC, OR_FIXED };

typedef struct or_pose {
    double R[9]; /* orientation of the child frame in the parent frame, row-major */
    double p[3]; /* child origin in parent coordinates */
} or_pose;

typedef struct or_body {
    int parent; /* body index, -1: the fixed base (world) */
    int type;
    or_pose pre, post;
    double axis[3];
    int coord; /* -1 for a fixed joint */
    double mult, offset;
    double mass, com[3], I[9];
    double damping, friction; /* on the joint's own velocity */
    char name[64];            /* the frame's name in the model: link<i> (DH), the child link (URDF) */
} or_body;

typedef struct or_robot {
    size_t nb, ncoords;
    or_body b[OR_MAX];
    double g[3];                   /* gravity in world coordinates */
    double motor[OR_MAX];          /* Im * kr^2 added to M[c][c] */
    char coord_name[OR_MAX][64];
    char root_name[64];            /* a URDF's root link ("" for DH tables) */
} or_robot;

/* Poses. */
void or_pose_identity(or_pose *t);
void or_pose_mul(const or_pose *a, const or_pose *b, or_pose *out); /* a then b */
void or_pose_rot(or_pose *t, const double axis[3], double angle);    /* about a unit axis */
void or_pose_rotx(or_pose *t, double a);
void or_pose_roty(or_pose *t, double a);
void or_pose_rotz(or_pose *t, double a);
void or_pose_trans(or_pose *t, double x, double y, double z);
/* t = t * (elementary transform) */
void or_pose_then(or_pose *t, const or_pose *b);

void or_robot_init(or_robot *r);
/* Appends a body; returns its index or -1 when full. */
int or_robot_add(or_robot *r, const or_body *b);

/* A Denavit-Hartenberg joint for coordinate `coord` after body `parent`:
 * standard (modified = 0) Rz(theta) Tz(d) Tx(a) Rx(alpha), modified
 * Rx(alpha) Tx(a) Rz(theta) Tz(d); revolute: theta = q + offset,
 * prismatic: d = q + offset.  Returns the body index. */
int or_robot_add_dh(or_robot *r, int parent, int modified, int prismatic, int coord, double a,
                    double alpha, double d, double theta, double offset, double mass,
                    const double com[3], const double I[9]);

/* Reads a URDF through src/import/xml.h.  0 on success, else -1 and a
 * message in err. */
int or_robot_from_urdf(or_robot *r, const char *text, size_t len, char *err, size_t errlen);

/* Inverse dynamics: tau[ncoords] = M qdd + C qd + (G if with_gravity),
 * friction excluded. */
void or_rnea(const or_robot *r, const double *q, const double *qd, const double *qdd,
             int with_gravity, double *tau);
/* The mass matrix M[ncoords*ncoords] by the composite-rigid-body algorithm. */
void or_crba(const or_robot *r, const double *q, double *M);
/* Forward kinematics: world[i] = world <- body i frame, for every body. */
void or_fk(const or_robot *r, const double *q, or_pose *world);
/* The body named `name`, or -1 (-2 for a URDF's root link: the world). */
int or_find_body(const or_robot *r, const char *name);
/* Friction forces D[ncoords] at velocity qd. */
void or_friction(const or_robot *r, const double *qd, double *D);

#define OR_PI 3.14159265358979323846

/* The two DH robots of shared/robots/README.md, typed in from the table
 * (not read from the examples' .sdm files, so the comparison stays
 * independent of the model reader), coordinates named q1, q2, ...:
 * the PUMA 560 (standard DH) and the Panda (modified DH). */
void or_robot_puma560(or_robot *r);
void or_robot_panda(or_robot *r);

#endif
