/* symdyn/symdyn.h -- the whole public API of symdyn. */
#ifndef SYMDYN_SYMDYN_H
#define SYMDYN_SYMDYN_H
#include "symdyn/version.h"
#include "symdyn/expr.h"
#include "symdyn/model.h"
#include "symdyn/codegen.h"
#include "symdyn/emit.h"
#include "symdyn/sim.h"
#include "symdyn/teach.h"
#include "symdyn/ident.h"
#include "symdyn/kinematics.h"
#endif
