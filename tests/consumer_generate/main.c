/* main.c -- uses the headers symdyn_generate() made from pendulum.sdm, in
 * double (robot.h) and float (robotf.h): M = m l^2, G = m g l cos q. */
#include <math.h>
#include <stdio.h>

#include "robot.h"
#include "robotf.h"

int main(void)
{
    robot_params p;
    robotf_params pf;
    double q[1] = {0.7}, M[1] = {0}, G[1] = {0};
    float qf[1] = {0.7f}, Mf[1] = {0}, Gf[1] = {0};
    double M_ref = 2.0 * 0.5 * 0.5, G_ref = 2.0 * 9.81 * 0.5 * cos(0.7);
    int ok;

    robot_default_params(&p);
    p.m = 2.0;
    p.l = 0.5;
    p.g = 9.81;
    p.F = 0.3;
    robot_mass_matrix(&p, q, M);
    robot_gravity(&p, q, G);
    robotf_default_params(&pf);
    pf.m = 2.0f;
    pf.l = 0.5f;
    pf.g = 9.81f;
    pf.F = 0.3f;
    robotf_mass_matrix(&pf, qf, Mf);
    robotf_gravity(&pf, qf, Gf);
    ok = robot_DOF == 1 && fabs(M[0] - M_ref) < 1e-12 && fabs(G[0] - G_ref) < 1e-12 &&
         fabs(Mf[0] - M_ref) < 1e-5 && fabs(Gf[0] - G_ref) < 1e-4;
    printf("generated: M = %.6f, G = %.6f; float: M = %.6f, G = %.6f: %s\n", M[0], G[0],
           (double)Mf[0], (double)Gf[0], ok ? "ok" : "WRONG");
    return ok ? 0 : 1;
}
