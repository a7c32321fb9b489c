/*
 * src/lagrange/frame_pose.h -- read access to the frame poses that
 * sd_model_derive composes (derive.c), for the layers above lagrange
 * (src/ident: the regressor and, later, kinematics).  One internal accessor
 * instead of a second copy of the composition.
 */
#ifndef SYMDYN_LAGRANGE_FRAME_POSE_H
#define SYMDYN_LAGRANGE_FRAME_POSE_H

#include "symdyn/model.h"

/* For every frame f of m (nf = its frame count): R[9f..9f+9) the world
 * rotation (row-major, columns the frame's axes in world coordinates),
 * p[3f..3f+3) the world origin, Jw[3nf + 3j + r] component r of the
 * body-frame angular velocity per unit velocity of coordinate j.  Arrays
 * are the caller's (9nf, 3nf and 3n nf entries); entries are in the same
 * (bounded) normal form derive() uses.  Returns the context's status. */
sd_status sd__model_frame_poses(const sd_model *m, sd_expr **R, sd_expr **p, sd_expr **Jw);
/* The number of frames of m. */
size_t sd__model_nframes(const sd_model *m);

#endif
