/*
 * examples/firmware/main.c -- the generated dynamics used as firmware uses
 * them: a 1 kHz control loop in single precision, no heap, no libraries
 * beyond <math.h>.
 *
 *   symdyn c examples/firmware/arm.sdm --float --prefix robot -o robot_dynamics.h
 *   cc -std=c99 -O2 -I. main.c -lm
 *
 * The controller is computed torque: tau = M(q) (qdd_ref + Kp e + Kd ed)
 * + C qd + G + D, evaluated with robot_inverse_dynamics; the "plant" is the
 * same model integrated with robot_forward_dynamics (semi-implicit Euler).
 * On a microcontroller the plant would be the real arm; the controller part
 * is what runs on the target.  Exits 0 when the arm tracks the reference.
 */
#include <math.h>
#include <stdio.h>

#include "robot_dynamics.h"

#define DT 0.001f
#define STEPS 3000

/* the reference trajectory: a slow sine on each joint */
static void reference(float t, float q[], float qd[], float qdd[])
{
    int i;
    for (i = 0; i < robot_DOF; i++) {
        float w = 1.0f + 0.5f * (float)i, a = 0.5f;
        q[i] = a * sinf(w * t);
        qd[i] = a * w * cosf(w * t);
        qdd[i] = -a * w * w * sinf(w * t);
    }
}

int main(void)
{
    robot_params p;
    robot_real q[robot_DOF] = {0.2f, -0.1f}, qd[robot_DOF] = {0.0f, 0.0f};
    robot_real qdd[robot_DOF], tau[robot_DOF], v[robot_DOF];
    float qr[robot_DOF], qdr[robot_DOF], qddr[robot_DOF], err = 0.0f;
    const float kp = 400.0f, kd = 40.0f;
    int k, i;

    robot_default_params(&p);
    for (k = 0; k < STEPS; k++) {
        float t = (float)k * DT;
        reference(t, qr, qdr, qddr);
        /* controller: computed torque */
        for (i = 0; i < robot_DOF; i++) v[i] = qddr[i] + kp * (qr[i] - q[i]) + kd * (qdr[i] - qd[i]);
        robot_inverse_dynamics(&p, q, qd, v, tau);
        /* plant: one step of the model */
        if (robot_forward_dynamics(&p, q, qd, tau, qdd) != 0) {
            printf("mass matrix not positive definite at step %d\n", k);
            return 1;
        }
        for (i = 0; i < robot_DOF; i++) {
            qd[i] += DT * qdd[i];
            q[i] += DT * qd[i];
        }
        if (k >= STEPS / 2)
            for (i = 0; i < robot_DOF; i++)
                if (fabsf(q[i] - qr[i]) > err) err = fabsf(q[i] - qr[i]);
    }
    printf("tracking error over the last %d ms: %.2e rad; energy %.4f J\n", STEPS / 2,
           (double)err, (double)(robot_kinetic_energy(&p, q, qd) + robot_potential_energy(&p, q)));
    return err < 1e-2f ? 0 : 1;
}
