/*
 * Feedthrough, after the Modelica Association's Reference FMUs "Feedthrough" and "Stair":
 * every output is its input (direct feedthrough, for Real, Integer,
 * Boolean, String and Enumeration), parameters of every type, and `counter`, which steps by
 * one at every full second (an event inside fmi2DoStep, as in Stair; a time event in Model
 * Exchange, where the model has no continuous states).
 *
 * Value references (one space per base type; Enumeration shares Integer's):
 *   Real:    0 time, 1 Float64_fixed_parameter, 2 Float64_tunable_parameter,
 *            3 Float64_continuous_input, 4 Float64_continuous_output,
 *            5 Float64_discrete_input, 6 Float64_discrete_output
 *   Integer: 0 Int32_parameter, 1 Int32_input, 2 Int32_output, 3 counter,
 *            4 Enumeration_parameter, 5 Enumeration_input, 6 Enumeration_output
 *   Boolean: 0 Boolean_parameter, 1 Boolean_input, 2 Boolean_output
 *   String:  0 String_parameter, 1 String_input, 2 String_output
 * Enumeration values are the items of the type Option: 1, 2, 3.
 *
 * For the FMI 3.0 description (modelDescription3.xml) also the types FMI 2.0 lacks, each an
 * input passed through to its output:
 *   Real:    7 Float32_continuous_input, 8 Float32_continuous_output
 *   Integer: 7/8 Int8, 9/10 UInt8, 11/12 Int16, 13/14 UInt16, 15/16 UInt32, 17/18 Int64,
 *            19/20 UInt64 (input/output)
 *   Binary:  0 Binary_input, 1 Binary_output
 *   Integer: 21 Binary_input_size, the bytes of Binary_input (output)
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "model.h"

const char MODEL_GUID[] = "{37B954F1-CC86-4D8F-B97F-C7C36F6670D2}";

#define TEXT 256
/* The integer inputs of the FMI 3.0 types (Int8 … UInt64 but Int32). */
#define WIDE 7

typedef struct {
    double real_fixed, real_tunable, real_continuous, real_discrete;
    int int_parameter, int_input, counter, enum_parameter, enum_input;
    int bool_parameter, bool_input;
    char string_parameter[TEXT], string_input[TEXT];
    double float32_input;
    int wide_input[WIDE];
    unsigned char binary_input[TEXT];
    size_t binary_size;
} Data;

const size_t MODEL_DATA_SIZE = sizeof(Data);

void model_reset(void *m) {
    Data *d = m;
    memset(d, 0, sizeof *d);
    d->int_parameter = 1;
    d->counter = 1;
    d->enum_parameter = 1;
    d->enum_input = 1;
    snprintf(d->string_parameter, TEXT, "%s", "Set me!");
    static const unsigned char binary_start[] = {0xFF, 0x00, 0xA5};
    memcpy(d->binary_input, binary_start, sizeof binary_start);
    d->binary_size = sizeof binary_start;
}

ModelStatus model_get_real(const void *m, double t, unsigned vr, double *value) {
    const Data *d = m;
    switch (vr) {
    case 0: *value = t; return MODEL_OK;
    case 1: *value = d->real_fixed; return MODEL_OK;
    case 2: *value = d->real_tunable; return MODEL_OK;
    case 3: case 4: *value = d->real_continuous; return MODEL_OK;
    case 5: case 6: *value = d->real_discrete; return MODEL_OK;
    case 7: case 8: *value = d->float32_input; return MODEL_OK;
    default: return MODEL_UNKNOWN_VR;
    }
}

ModelStatus model_set_real(void *m, ModelPhase phase, unsigned vr, double value) {
    Data *d = m;
    switch (vr) {
    case 1:
        if (phase != MODEL_SETUP) return MODEL_NOT_SETTABLE;
        d->real_fixed = value;
        return MODEL_OK;
    case 2: d->real_tunable = value; return MODEL_OK;
    case 3: d->real_continuous = value; return MODEL_OK;
    case 5: d->real_discrete = value; return MODEL_OK;
    case 7: d->float32_input = value; return MODEL_OK;
    case 0: case 4: case 6: case 8: return MODEL_NOT_SETTABLE;
    default: return MODEL_UNKNOWN_VR;
    }
}

ModelStatus model_get_integer(const void *m, unsigned vr, int *value) {
    const Data *d = m;
    switch (vr) {
    case 0: *value = d->int_parameter; return MODEL_OK;
    case 1: case 2: *value = d->int_input; return MODEL_OK;
    case 3: *value = d->counter; return MODEL_OK;
    case 4: *value = d->enum_parameter; return MODEL_OK;
    case 5: case 6: *value = d->enum_input; return MODEL_OK;
    case 21: *value = (int)d->binary_size; return MODEL_OK;
    default:
        if (vr >= 7 && vr < 7 + 2 * WIDE) {
            *value = d->wide_input[(vr - 7) / 2];
            return MODEL_OK;
        }
        return MODEL_UNKNOWN_VR;
    }
}

static int is_option(int value) { return value >= 1 && value <= 3; }

ModelStatus model_set_integer(void *m, ModelPhase phase, unsigned vr, int value) {
    Data *d = m;
    switch (vr) {
    case 0:
        if (phase != MODEL_SETUP) return MODEL_NOT_SETTABLE;
        d->int_parameter = value;
        return MODEL_OK;
    case 1: d->int_input = value; return MODEL_OK;
    case 4:
        if (phase != MODEL_SETUP) return MODEL_NOT_SETTABLE;
        if (!is_option(value)) return MODEL_BAD_VALUE;
        d->enum_parameter = value;
        return MODEL_OK;
    case 5:
        if (!is_option(value)) return MODEL_BAD_VALUE;
        d->enum_input = value;
        return MODEL_OK;
    case 2: case 3: case 6: case 21: return MODEL_NOT_SETTABLE;
    default:
        if (vr >= 7 && vr < 7 + 2 * WIDE) {
            if ((vr - 7) % 2 == 1) return MODEL_NOT_SETTABLE;
            d->wide_input[(vr - 7) / 2] = value;
            return MODEL_OK;
        }
        return MODEL_UNKNOWN_VR;
    }
}

ModelStatus model_get_boolean(const void *m, unsigned vr, int *value) {
    const Data *d = m;
    switch (vr) {
    case 0: *value = d->bool_parameter; return MODEL_OK;
    case 1: case 2: *value = d->bool_input; return MODEL_OK;
    default: return MODEL_UNKNOWN_VR;
    }
}

ModelStatus model_set_boolean(void *m, ModelPhase phase, unsigned vr, int value) {
    Data *d = m;
    if (vr <= 2 && value != 0 && value != 1) return MODEL_BAD_VALUE;
    switch (vr) {
    case 0:
        if (phase != MODEL_SETUP) return MODEL_NOT_SETTABLE;
        d->bool_parameter = value;
        return MODEL_OK;
    case 1: d->bool_input = value; return MODEL_OK;
    case 2: return MODEL_NOT_SETTABLE;
    default: return MODEL_UNKNOWN_VR;
    }
}

ModelStatus model_get_string(const void *m, unsigned vr, const char **value) {
    const Data *d = m;
    switch (vr) {
    case 0: *value = d->string_parameter; return MODEL_OK;
    case 1: case 2: *value = d->string_input; return MODEL_OK;
    default: return MODEL_UNKNOWN_VR;
    }
}

static ModelStatus copy_text(char *to, const char *from) {
    if (strlen(from) >= TEXT) return MODEL_BAD_VALUE;
    snprintf(to, TEXT, "%s", from);
    return MODEL_OK;
}

ModelStatus model_set_string(void *m, ModelPhase phase, unsigned vr, const char *value) {
    Data *d = m;
    switch (vr) {
    case 0:
        if (phase != MODEL_SETUP) return MODEL_NOT_SETTABLE;
        return copy_text(d->string_parameter, value);
    case 1: return copy_text(d->string_input, value);
    case 2: return MODEL_NOT_SETTABLE;
    default: return MODEL_UNKNOWN_VR;
    }
}

ModelStatus model_get_binary(const void *m, unsigned vr, const unsigned char **value,
                             size_t *size) {
    const Data *d = m;
    if (vr > 1) return MODEL_UNKNOWN_VR;
    *value = d->binary_input;
    *size = d->binary_size;
    return MODEL_OK;
}

ModelStatus model_set_binary(void *m, ModelPhase phase, unsigned vr, const unsigned char *value,
                             size_t size) {
    Data *d = m;
    (void)phase;
    if (vr == 1) return MODEL_NOT_SETTABLE;
    if (vr != 0) return MODEL_UNKNOWN_VR;
    if (size > TEXT) return MODEL_BAD_VALUE;
    if (size > 0) memcpy(d->binary_input, value, size);
    d->binary_size = size;
    return MODEL_OK;
}

/* Stair: counter steps by one at every full second crossed in (t, t + h]. */
const char *model_do_step(void *m, double t, double h) {
    Data *d = m;
    double eps = 1e-9 * h;
    d->counter += (int)(floor(t + h + eps) - floor(t + eps));
    return NULL;
}

#ifdef MODEL_EXCHANGE
const size_t MODEL_NX = 0;
const size_t MODEL_NZ = 0;


/* The counter is 1 + floor(t): its next step is at t = counter. */
void model_event(void *m, double t, int *changed, double *next, int *terminate) {
    Data *d = m;
    (void)changed, (void)terminate;
    while (t >= d->counter) d->counter++;
    *next = d->counter;
}
#endif
