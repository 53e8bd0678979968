/*
 * StateSpace, after the Modelica Association's Reference FMU of that name (with fixed sizes):
 * der(x) = A x + B u, y = C x + D u with two states, two inputs and two outputs, every
 * quantity an array of the FMI 3.0 description (the model has no FMI 2.0 description). A
 * co-simulation step is classical Runge-Kutta in substeps of at most 1 ms.
 *
 * Real value references (an array of n elements occupies n consecutive ones, row-major):
 *   0 time, 1-4 A, 5-8 B, 9-12 C, 13-16 D, 17-18 u, 19-20 y, 21-22 x, 23-24 der(x).
 */
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "model.h"

const char MODEL_GUID[] = "{5B7C3F0E-8D41-4A1B-9E62-0C3D5A7F9B14}";

enum { N = 2, A0 = 1, B0 = 5, C0 = 9, D0 = 13, U0 = 17, Y0 = 19, X0 = 21, DX0 = 23, END = 25 };

typedef struct {
    double A[N * N], B[N * N], C[N * N], D[N * N], u[N], x[N];
} Data;

const size_t MODEL_DATA_SIZE = sizeof(Data);

void model_reset(void *m) {
    Data *d = m;
    /* A lightly damped oscillator (natural frequency 2 rad/s, damping ratio 0.1) driven by
     * u through B = I, observed through C = I, no feedthrough. */
    static const double A[] = {0.0, 1.0, -4.0, -0.4}, I[] = {1.0, 0.0, 0.0, 1.0};
    memcpy(d->A, A, sizeof A);
    memcpy(d->B, I, sizeof I);
    memcpy(d->C, I, sizeof I);
    memset(d->D, 0, sizeof d->D);
    memset(d->u, 0, sizeof d->u);
    d->x[0] = 1.0;
    d->x[1] = 0.0;
}

size_t model_real_elements(unsigned vr) {
    switch (vr) {
    case A0: case B0: case C0: case D0: return N * N;
    case U0: case Y0: case X0: case DX0: return N;
    default: return 1;
    }
}

/* out = M v + P w for N x N matrices. */
static void affine(const double M[], const double v[], const double P[], const double w[],
                   double out[]) {
    for (int i = 0; i < N; i++) {
        out[i] = 0.0;
        for (int j = 0; j < N; j++) out[i] += M[i * N + j] * v[j] + P[i * N + j] * w[j];
    }
}

static double *slot(Data *d, unsigned vr) {
    if (vr >= A0 && vr < B0) return &d->A[vr - A0];
    if (vr >= B0 && vr < C0) return &d->B[vr - B0];
    if (vr >= C0 && vr < D0) return &d->C[vr - C0];
    if (vr >= D0 && vr < U0) return &d->D[vr - D0];
    if (vr >= U0 && vr < Y0) return &d->u[vr - U0];
    if (vr >= X0 && vr < DX0) return &d->x[vr - X0];
    return NULL;
}

ModelStatus model_get_real(const void *m, double t, unsigned vr, double *value) {
    const Data *d = m;
    double out[N];
    if (vr == 0) {
        *value = t;
    } else if (vr >= Y0 && vr < X0) {
        affine(d->C, d->x, d->D, d->u, out);
        *value = out[vr - Y0];
    } else if (vr >= DX0 && vr < END) {
        affine(d->A, d->x, d->B, d->u, out);
        *value = out[vr - DX0];
    } else {
        double *p = slot((Data *)m, vr);
        if (p == NULL) return MODEL_UNKNOWN_VR;
        *value = *p;
    }
    return MODEL_OK;
}

ModelStatus model_set_real(void *m, ModelPhase phase, unsigned vr, double value) {
    double *p = slot(m, vr);
    if (p == NULL) return vr < END ? MODEL_NOT_SETTABLE : MODEL_UNKNOWN_VR;
    /* The matrices are fixed parameters and x has initial="exact": before initialization
     * only; u is an input. */
    if (phase != MODEL_SETUP && !(vr >= U0 && vr < Y0)) return MODEL_NOT_SETTABLE;
    if (!isfinite(value)) return MODEL_BAD_VALUE;
    *p = value;
    return MODEL_OK;
}

const char *model_do_step(void *m, double t, double h) {
    Data *d = m;
    (void)t;
    int steps = (int)ceil(h / 1e-3 - 1e-9);
    double dt = h / steps;
    for (int s = 0; s < steps; s++) {
        double k[4][N], y[N];
        affine(d->A, d->x, d->B, d->u, k[0]);
        for (int stage = 1; stage < 4; stage++) {
            double f = stage == 3 ? dt : dt / 2;
            for (int i = 0; i < N; i++) y[i] = d->x[i] + f * k[stage - 1][i];
            affine(d->A, y, d->B, d->u, k[stage]);
        }
        for (int i = 0; i < N; i++)
            d->x[i] += dt / 6 * (k[0][i] + 2 * k[1][i] + 2 * k[2][i] + k[3][i]);
    }
    return NULL;
}

#ifdef MODEL_EXCHANGE
const size_t MODEL_NX = N;
const size_t MODEL_NZ = 0;

void model_get_states(const void *m, double x[]) { memcpy(x, ((const Data *)m)->x, N * sizeof *x); }
void model_set_states(void *m, const double x[]) { memcpy(((Data *)m)->x, x, N * sizeof *x); }
void model_derivatives(const void *m, double t, double dx[]) {
    const Data *d = m;
    (void)t;
    affine(d->A, d->x, d->B, d->u, dx);
}
#endif
