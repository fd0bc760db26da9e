/* The model of the foreign test plants (foreign_plant.c: FMI 2.0,
 * foreign_plant3.c: FMI 3.0): the linear EHA of A(47) as a third-order chain,
 *   x''' = gain u - omega_n2 x' - two_zeta_omega_n x'',
 * integrated over each communication step with `substeps` classical
 * Runge-Kutta steps. */
#ifndef FOREIGN_MODEL_H
#define FOREIGN_MODEL_H
#include <math.h>

typedef struct {
    double u, x[3];
    double gain, wn2, two_zeta_wn, x0;
    int substeps, steps;
} Model;

static void model_defaults(Model *m) {
    m->gain = 13.1;
    m->wn2 = 39165.0;
    m->two_zeta_wn = 39.53;
    m->substeps = 10;
}

/* NULL, or why the parameters are refused. */
static const char *model_start(Model *m) {
    if (m->substeps < 1) return "substeps must be at least 1";
    if (!(m->wn2 > 0.0) || !(m->two_zeta_wn >= 0.0)) return "omega_n2 must be > 0 and two_zeta_omega_n >= 0";
    m->x[0] = m->x0;
    m->x[1] = m->x[2] = 0.0;
    return 0;
}

static void model_rhs(const Model *m, const double x[3], double dx[3]) {
    dx[0] = x[1];
    dx[1] = x[2];
    dx[2] = m->gain * m->u - m->wn2 * x[1] - m->two_zeta_wn * x[2];
}

/* One communication step of length h; 0 when the state is no longer finite. */
static int model_step(Model *m, double h) {
    double dt = h / m->substeps;
    for (int s = 0; s < m->substeps; s++) {
        double k1[3], k2[3], k3[3], k4[3], y[3];
        model_rhs(m, m->x, k1);
        for (int i = 0; i < 3; i++) y[i] = m->x[i] + 0.5 * dt * k1[i];
        model_rhs(m, y, k2);
        for (int i = 0; i < 3; i++) y[i] = m->x[i] + 0.5 * dt * k2[i];
        model_rhs(m, y, k3);
        for (int i = 0; i < 3; i++) y[i] = m->x[i] + dt * k3[i];
        model_rhs(m, y, k4);
        for (int i = 0; i < 3; i++) m->x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    m->steps++;
    return isfinite(m->x[0]) && isfinite(m->x[1]) && isfinite(m->x[2]);
}
#endif
