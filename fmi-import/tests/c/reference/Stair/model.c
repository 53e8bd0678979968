/*
 * Stair, after the Reference FMU of that name: the Integer output counter starts at 1 and
 * goes up by one every second, at time events (Model Exchange: nextEventTime = the next
 * whole second; co-simulation: counted in fmi2DoStep).
 *
 * With the parameter last > 0 the model ends the simulation (terminateSimulation) at the
 * event where the counter reaches it.
 *
 * Real value reference 0 time; Integer value references 1 counter, 2 last.
 */
#include <math.h>
#include <stddef.h>

#include "model.h"

const char MODEL_GUID[] = "{BD403596-3166-4232-ABC2-132BDF73E644}";

typedef struct {
    int counter, last;
    double next;
} Data;

const size_t MODEL_DATA_SIZE = sizeof(Data);

void model_reset(void *m) {
    Data *d = m;
    d->counter = 1;
    d->last = 0;
    d->next = 1.0;
}

ModelStatus model_get_real(const void *m, double t, unsigned vr, double *value) {
    (void)m;
    if (vr != 0) return MODEL_UNKNOWN_VR;
    *value = t;
    return MODEL_OK;
}
ModelStatus model_set_real(void *m, ModelPhase phase, unsigned vr, double value) {
    (void)m, (void)phase, (void)value;
    return vr == 0 ? MODEL_NOT_SETTABLE : MODEL_UNKNOWN_VR;
}
ModelStatus model_get_integer(const void *m, unsigned vr, int *value) {
    const Data *d = m;
    if (vr == 1) *value = d->counter;
    else if (vr == 2) *value = d->last;
    else return MODEL_UNKNOWN_VR;
    return MODEL_OK;
}
ModelStatus model_set_integer(void *m, ModelPhase phase, unsigned vr, int value) {
    Data *d = m;
    if (vr == 2 && phase == MODEL_SETUP) {
        d->last = value;
        return MODEL_OK;
    }
    return vr == 1 || vr == 2 ? MODEL_NOT_SETTABLE : MODEL_UNKNOWN_VR;
}

/* Every whole second reached by t + h (to rounding) counts. */
const char *model_do_step(void *m, double t, double h) {
    Data *d = m;
    while (d->next <= t + h + 1e-9 * h) {
        d->counter++;
        d->next += 1.0;
    }
    return NULL;
}

const size_t MODEL_NX = 0;
const size_t MODEL_NZ = 0;

void model_event(void *m, double t, int *changed, double *next, int *terminate) {
    Data *d = m;
    (void)changed;
    if (t >= d->next) {
        d->counter++;
        d->next += 1.0;
    }
    *next = d->next;
    *terminate = d->last > 0 && d->counter >= d->last;
}
