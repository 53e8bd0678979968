/*
 * BouncingBall, after the Modelica Association's Reference FMU of that name: a ball falls from h = 1 m under the acceleration g and bounces with
 * the coefficient of restitution e. Each flight is integrated exactly inside fmi2DoStep; a
 * bounce (h reaches 0) is an event inside the step that resets the state, v := -e v. A ball
 * that leaves the ground slower than v_min rests there (h = v = der(v) = 0).
 *
 * In Model Exchange the states are h and v, the indicator is h (1 while resting), and the
 * bounce is the discrete update at its zero.
 *
 * Real value references: 0 time, 1 h, 2 der(h), 3 v, 4 der(v), 5 g, 6 e, 7 v_min, and for
 * the FMI 3.0 description (whose event indicators are variables) 8 the indicator.
 * As in the Reference FMU, the model description lists the parameter g as a dependency of
 * der(v), which FMI 2.0 §2.2.8 does not allow (only inputs, states and time are Knowns).
 */
#include <float.h>
#include <math.h>
#include <stddef.h>

#include "model.h"

const char MODEL_GUID[] = "{1AE5E10D-9521-4DE3-80B9-D0EAAA7D5AF1}";

typedef struct {
    double h, v, g, e, v_min;
    int resting;
} Data;

const size_t MODEL_DATA_SIZE = sizeof(Data);

void model_reset(void *m) {
    Data *d = m;
    d->h = 1.0;
    d->v = 0.0;
    d->g = -9.81;
    d->e = 0.7;
    d->v_min = 0.1;
    d->resting = 0;
}

ModelStatus model_get_real(const void *m, double t, unsigned vr, double *value) {
    const Data *d = m;
    switch (vr) {
    case 0: *value = t; return MODEL_OK;
    case 1: *value = d->h; return MODEL_OK;
    case 2: *value = d->v; return MODEL_OK;
    case 3: *value = d->v; return MODEL_OK;
    case 4: *value = d->resting ? 0.0 : d->g; return MODEL_OK;
    case 5: *value = d->g; return MODEL_OK;
    case 6: *value = d->e; return MODEL_OK;
    case 7: *value = d->v_min; return MODEL_OK;
    case 8: *value = d->resting ? 1.0 : d->h; return MODEL_OK;
    default: return MODEL_UNKNOWN_VR;
    }
}

ModelStatus model_set_real(void *m, ModelPhase phase, unsigned vr, double value) {
    Data *d = m;
    switch (vr) {
    case 1: /* h and v: initial="exact", start values before initialization */
        if (phase != MODEL_SETUP) return MODEL_NOT_SETTABLE;
        if (!(value >= 0.0)) return MODEL_BAD_VALUE;
        d->h = value;
        d->resting = 0;
        return MODEL_OK;
    case 3:
        if (phase != MODEL_SETUP) return MODEL_NOT_SETTABLE;
        d->v = value;
        d->resting = 0;
        return MODEL_OK;
    case 5: /* g: fixed */
        if (phase != MODEL_SETUP) return MODEL_NOT_SETTABLE;
        if (!(value < 0.0)) return MODEL_BAD_VALUE;
        d->g = value;
        return MODEL_OK;
    case 6: /* e: tunable */
        if (!(value >= 0.0 && value <= 1.0)) return MODEL_BAD_VALUE;
        d->e = value;
        return MODEL_OK;
    case 0: case 2: case 4: case 7: case 8: return MODEL_NOT_SETTABLE;
    default: return MODEL_UNKNOWN_VR;
    }
}


/* Flights and bounces from t to t + step. */
const char *model_do_step(void *m, double t, double step) {
    Data *d = m;
    (void)t;
    double left = step;
    for (int bounces = 0; left > 0.0 && !d->resting; bounces++) {
        if (bounces > 100000) return "too many bounces in one step";
        /* The time to impact: the positive root of h + v tau + g tau^2 / 2 = 0 (g < 0). */
        double tau = (d->v + sqrt(fmax(d->v * d->v - 2.0 * d->g * d->h, 0.0))) / -d->g;
        tau = fmax(tau, 0.0);
        if (tau > left) {
            d->h += left * (d->v + 0.5 * d->g * left);
            d->v += d->g * left;
            return NULL;
        }
        /* The bounce: an event inside the step that resets the state. */
        d->v = -d->e * (d->v + d->g * tau);
        d->h = 0.0;
        left -= tau;
        if (d->v < d->v_min) {
            d->v = 0.0;
            d->resting = 1;
        }
    }
    return NULL;
}

#ifdef MODEL_EXCHANGE
const size_t MODEL_NX = 2;
const size_t MODEL_NZ = 1;

void model_get_states(const void *m, double x[]) {
    const Data *d = m;
    x[0] = d->h;
    x[1] = d->v;
}

void model_set_states(void *m, const double x[]) {
    Data *d = m;
    d->h = x[0];
    d->v = x[1];
}

void model_derivatives(const void *m, double t, double dx[]) {
    const Data *d = m;
    (void)t;
    dx[0] = d->resting ? 0.0 : d->v;
    dx[1] = d->resting ? 0.0 : d->g;
}

void model_indicators(const void *m, double t, double z[]) {
    const Data *d = m;
    (void)t;
    z[0] = d->resting ? 1.0 : d->h;
}

void model_event(void *m, double t, int *changed, double *next, int *terminate) {
    Data *d = m;
    (void)t;
    (void)next;
    (void)terminate;
    if (!d->resting && d->h <= 0.0 && d->v < 0.0) {
        /* Just above the ground, so that the indicator does not start the next flight at
         * its zero (which would be a second crossing as it leaves it). */
        d->h = DBL_MIN;
        d->v = -d->e * d->v;
        if (d->v < d->v_min) {
            d->h = 0.0;
            d->v = 0.0;
            d->resting = 1;
        }
        *changed = 1;
    }
}
#endif
