/*
 * The model half of the reference-shaped test FMUs (after the Modelica Association's
 * Reference FMUs: one folder per model, everything shared written once in fmu_base.c).
 *
 * fmu_base.c implements every FMI 2.0 co-simulation entry point (and, with
 * -DMODEL_EXCHANGE, the Model Exchange ones): the call-order state
 * machine, the GUID check, argument checks, logging, the time. A model (<Model>/model.c)
 * supplies its GUID, the size of its data, its start values, get/set by value reference and
 * its step. Get/set return a ModelStatus; the base turns anything but MODEL_OK into a logged
 * fmi2Error naming the function and the value reference.
 *
 * fmu_base3.c implements the FMI 3.0 entry points over the same hooks (see "FMI 3.0" below).
 */
#ifndef REFERENCE_MODEL_H
#define REFERENCE_MODEL_H

#include <stddef.h>

typedef enum {
    MODEL_OK,
    MODEL_UNKNOWN_VR,    /* no variable of this type has the value reference */
    MODEL_NOT_SETTABLE,  /* not settable now (output, fixed parameter after initialization) */
    MODEL_BAD_VALUE      /* outside the variable's range (e.g. not an enumeration item) */
} ModelStatus;

/* Where the FMU is in its life: fixed parameters and start values may be set only before
 * fmi2ExitInitializationMode (MODEL_SETUP); tunable parameters and inputs always. */
typedef enum { MODEL_SETUP, MODEL_STEPPING } ModelPhase;

extern const char MODEL_GUID[];
extern const size_t MODEL_DATA_SIZE;

/* The start values of every variable (fmi2Instantiate, fmi2Reset). */
void model_reset(void *m);

/* `t` is the current communication point, for the independent variable. */
ModelStatus model_get_real(const void *m, double t, unsigned vr, double *value);
ModelStatus model_get_integer(const void *m, unsigned vr, int *value);
ModelStatus model_get_boolean(const void *m, unsigned vr, int *value);
/* The string stays valid until the next call into the FMU. */
ModelStatus model_get_string(const void *m, unsigned vr, const char **value);

ModelStatus model_set_real(void *m, ModelPhase phase, unsigned vr, double value);
ModelStatus model_set_integer(void *m, ModelPhase phase, unsigned vr, int value);
ModelStatus model_set_boolean(void *m, ModelPhase phase, unsigned vr, int value);
ModelStatus model_set_string(void *m, ModelPhase phase, unsigned vr, const char *value);

/* Advances the model from t to t + h. Returns NULL, or why the step failed. */
const char *model_do_step(void *m, double t, double h);

#ifdef MODEL_EXCHANGE
/* Models compiled with -DMODEL_EXCHANGE also supply their continuous states (MODEL_NX of
 * them, nominal 1) and event indicators (MODEL_NZ), and their discrete update at an event. */
extern const size_t MODEL_NX;
extern const size_t MODEL_NZ;
void model_get_states(const void *m, double x[]);
void model_set_states(void *m, const double x[]);
void model_derivatives(const void *m, double t, double dx[]);
void model_indicators(const void *m, double t, double z[]);
/* The discrete update of an event at t: *changed = 1 when the states jumped; *next = the
 * next time event (INFINITY: none); *terminate = 1 to end the simulation. */
void model_event(void *m, double t, int *changed, double *next, int *terminate);
#endif

/*
 * FMI 3.0 (fmu_base3.c). FMI 3.0 value references are unique across types, so an FMI 3.0
 * description writes each variable's as SPACE * 1000 + the model's value reference, where
 * the space names the FMI 3.0 type: Float64 and Float32 variables reach model_get/set_real,
 * the integer types and Enumerations (Int64) model_get/set_integer (values outside int are
 * refused), Boolean, String and Binary their own hooks. A Float64/Float32 array of n elements
 * with model value reference v occupies v … v + n - 1 (model_real_elements(v) = n).
 */
enum {
    SPACE_FLOAT64, SPACE_FLOAT32, SPACE_INT8, SPACE_UINT8, SPACE_INT16, SPACE_UINT16,
    SPACE_INT32, SPACE_UINT32, SPACE_INT64, SPACE_UINT64, SPACE_BOOLEAN, SPACE_STRING,
    SPACE_BINARY
};
#define SPACE_SIZE 1000u

/* Elements of the Real variable at vr (1 for a scalar; the default). */
size_t model_real_elements(unsigned vr);
/* The bytes stay valid until the next call into the FMU. */
ModelStatus model_get_binary(const void *m, unsigned vr, const unsigned char **value,
                             size_t *size);
ModelStatus model_set_binary(void *m, ModelPhase phase, unsigned vr, const unsigned char *value,
                             size_t size);

#endif
