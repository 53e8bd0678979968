/*
 * The Van der Pol oscillator, after the Reference FMU of that name:
 * der(x0) = x1, der(x1) = mu ((1 - x0^2) x1 - x0), x0(0) = 2, x1(0) = 0, mu = 1.
 * Co-simulation steps are classic Runge-Kutta with substeps of at most 1e-4 s (global error
 * ~1e-13), an independent integration to check a master's Model Exchange one against.
 *
 * Real value references: 0 time, 1 x0, 2 der(x0), 3 x1, 4 der(x1), 5 mu.
 */
#include <math.h>
#include <stddef.h>

#include "model.h"

const char MODEL_GUID[] = "{8C4E810F-3DF3-4A00-8276-176FA3C9F9E0}";

typedef struct {
    double x0, x1, mu;
} Data;

const size_t MODEL_DATA_SIZE = sizeof(Data);

void model_reset(void *m) {
    Data *d = m;
    d->x0 = 2.0;
    d->x1 = 0.0;
    d->mu = 1.0;
}

static void rhs(double mu, const double x[2], double dx[2]) {
    dx[0] = x[1];
    dx[1] = mu * ((1.0 - x[0] * x[0]) * x[1] - x[0]);
}

ModelStatus model_get_real(const void *m, double t, unsigned vr, double *value) {
    const Data *d = m;
    double x[2] = {d->x0, d->x1}, dx[2];
    rhs(d->mu, x, dx);
    switch (vr) {
    case 0: *value = t; return MODEL_OK;
    case 1: *value = d->x0; return MODEL_OK;
    case 2: *value = dx[0]; return MODEL_OK;
    case 3: *value = d->x1; return MODEL_OK;
    case 4: *value = dx[1]; return MODEL_OK;
    case 5: *value = d->mu; return MODEL_OK;
    default: return MODEL_UNKNOWN_VR;
    }
}

ModelStatus model_set_real(void *m, ModelPhase phase, unsigned vr, double value) {
    Data *d = m;
    if (phase != MODEL_SETUP) return vr <= 5 ? MODEL_NOT_SETTABLE : MODEL_UNKNOWN_VR;
    switch (vr) {
    case 1: d->x0 = value; return MODEL_OK;
    case 3: d->x1 = value; return MODEL_OK;
    case 5: d->mu = value; return MODEL_OK;
    case 0: case 2: case 4: return MODEL_NOT_SETTABLE;
    default: return MODEL_UNKNOWN_VR;
    }
}


const char *model_do_step(void *m, double t, double h) {
    Data *d = m;
    (void)t;
    int n = (int)ceil(h / 1e-4);
    double dt = h / n, x[2] = {d->x0, d->x1};
    for (int i = 0; i < n; i++) {
        double k1[2], k2[2], k3[2], k4[2], y[2];
        rhs(d->mu, x, k1);
        for (int j = 0; j < 2; j++) y[j] = x[j] + 0.5 * dt * k1[j];
        rhs(d->mu, y, k2);
        for (int j = 0; j < 2; j++) y[j] = x[j] + 0.5 * dt * k2[j];
        rhs(d->mu, y, k3);
        for (int j = 0; j < 2; j++) y[j] = x[j] + dt * k3[j];
        rhs(d->mu, y, k4);
        for (int j = 0; j < 2; j++) x[j] += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
    }
    d->x0 = x[0];
    d->x1 = x[1];
    return NULL;
}

const size_t MODEL_NX = 2;
const size_t MODEL_NZ = 0;

void model_get_states(const void *m, double x[]) {
    const Data *d = m;
    x[0] = d->x0;
    x[1] = d->x1;
}
void model_set_states(void *m, const double x[]) {
    Data *d = m;
    d->x0 = x[0];
    d->x1 = x[1];
}
void model_derivatives(const void *m, double t, double dx[]) {
    const Data *d = m;
    double x[2] = {d->x0, d->x1};
    (void)t;
    rhs(d->mu, x, dx);
}
