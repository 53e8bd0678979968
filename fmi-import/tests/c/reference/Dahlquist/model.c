/*
 * Dahlquist's test equation der(x) = -k x, after the Reference FMU of that name; x(0) = 1.
 * Co-simulation steps are exact (x := x e^{-k h}), so a master's Model Exchange
 * integration of it can be checked against e^{-k t}.
 *
 * Real value references: 0 time, 1 x, 2 der(x), 3 k.
 */
#include <math.h>
#include <stddef.h>

#include "model.h"

const char MODEL_GUID[] = "{221063D2-EF4A-45FE-B954-B5BFEEA9A59B}";

typedef struct {
    double x, k;
} Data;

const size_t MODEL_DATA_SIZE = sizeof(Data);

void model_reset(void *m) {
    Data *d = m;
    d->x = 1.0;
    d->k = 1.0;
}

ModelStatus model_get_real(const void *m, double t, unsigned vr, double *value) {
    const Data *d = m;
    switch (vr) {
    case 0: *value = t; return MODEL_OK;
    case 1: *value = d->x; return MODEL_OK;
    case 2: *value = -d->k * d->x; return MODEL_OK;
    case 3: *value = d->k; return MODEL_OK;
    default: return MODEL_UNKNOWN_VR;
    }
}

ModelStatus model_set_real(void *m, ModelPhase phase, unsigned vr, double value) {
    Data *d = m;
    switch (vr) {
    case 1:
        if (phase != MODEL_SETUP) return MODEL_NOT_SETTABLE;
        d->x = value;
        return MODEL_OK;
    case 3:
        if (phase != MODEL_SETUP) return MODEL_NOT_SETTABLE;
        d->k = value;
        return MODEL_OK;
    case 0: case 2: return MODEL_NOT_SETTABLE;
    default: return MODEL_UNKNOWN_VR;
    }
}


const char *model_do_step(void *m, double t, double h) {
    Data *d = m;
    (void)t;
    d->x *= exp(-d->k * h);
    return NULL;
}

const size_t MODEL_NX = 1;
const size_t MODEL_NZ = 0;

void model_get_states(const void *m, double x[]) { x[0] = ((const Data *)m)->x; }
void model_set_states(void *m, const double x[]) { ((Data *)m)->x = x[0]; }
void model_derivatives(const void *m, double t, double dx[]) {
    const Data *d = m;
    (void)t;
    dx[0] = -d->k * d->x;
}
