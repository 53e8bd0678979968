/*
 * The FMI 3.0 entry points of the reference-shaped test FMUs, over the same model hooks as
 * fmu_base.c (model.h; a model folder's modelDescription3.xml declares the FMI 3.0 face).
 * Compiled at test time with one model:
 *
 *     cc -shared -fPIC -I ../../../test-support/c -I tests/c/reference tests/c/reference/fmu_base3.c tests/c/reference/model_defaults.c <Model>/model.c
 *
 * Co-Simulation without event mode or early return, and (with -DMODEL_EXCHANGE) Model
 * Exchange, under the state machine of FMI 3.0 §3.2 and §4.2: every entry point first checks
 * that it may be called in the current state (one bit mask per function), then its pointers
 * and array sizes; a refused call is a logged fmi3Error that puts the instance into the error
 * state, where only fmi3Reset, fmi3FreeInstance and the getters are allowed. Clocks, FMU
 * states, partial derivatives, configuration mode and Scheduled Execution are not offered
 * (the descriptions say so): those functions return fmi3Error naming themselves.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model.h"

#include "fmi3_types.h"

/* The states of FMI 3.0 §3.2 (Model Exchange) and §4.2 (Co-Simulation), one bit each. */
enum {
    INSTANTIATED = 1 << 0,
    INITIALIZATION = 1 << 1,
    EVENT_MODE = 1 << 2,
    CONTINUOUS_TIME = 1 << 3,
    STEP_MODE = 1 << 4,
    TERMINATED = 1 << 5,
    ERROR = 1 << 6
};
#define ANY_STATE                                                                          \
    (INSTANTIATED | INITIALIZATION | EVENT_MODE | CONTINUOUS_TIME | STEP_MODE | TERMINATED | \
     ERROR)
#define MASK_GET                                                                           \
    (INSTANTIATED | INITIALIZATION | EVENT_MODE | CONTINUOUS_TIME | STEP_MODE | TERMINATED | \
     ERROR)
#define MASK_SET_FLOAT                                                                     \
    (INSTANTIATED | INITIALIZATION | EVENT_MODE | CONTINUOUS_TIME | STEP_MODE | TERMINATED)
/* Discrete types are not set in continuous-time mode. */
#define MASK_SET_DISCRETE (INSTANTIATED | INITIALIZATION | EVENT_MODE | STEP_MODE | TERMINATED)
#define MASK_TERMINATE (EVENT_MODE | CONTINUOUS_TIME | STEP_MODE)
#define MASK_MODEL_EQUATIONS (INITIALIZATION | EVENT_MODE | CONTINUOUS_TIME | TERMINATED)

typedef struct {
    fmi3LogMessageCallback logger;
    fmi3InstanceEnvironment env;
    char name[64];
    int logging;
    int state;
    double time;
    void *model;
    int model_exchange;
} Inst;

static const char *state_name(int state) {
    switch (state) {
    case INSTANTIATED: return "Instantiated";
    case INITIALIZATION: return "InitializationMode";
    case EVENT_MODE: return "EventMode";
    case CONTINUOUS_TIME: return "ContinuousTimeMode";
    case STEP_MODE: return "StepMode";
    case TERMINATED: return "Terminated";
    default: return "Error";
    }
}

/* Formats and passes a message to the importer's logger (errors always, the rest when
 * logging is on). */
static void log_message(const Inst *inst, fmi3Status status, const char *format, ...) {
    if (inst->logger == NULL || (!inst->logging && status < fmi3Error)) return;
    char text[512];
    va_list args;
    va_start(args, format);
    vsnprintf(text, sizeof text, format, args);
    va_end(args);
    inst->logger(inst->env, status, "logAll", text);
}

static fmi3Status fail(Inst *inst) {
    inst->state = ERROR;
    return fmi3Error;
}

/* The guard at the top of every entry point. */
#define GUARD(c, function, mask)                                                           \
    Inst *inst = (c);                                                                      \
    if (inst == NULL) return fmi3Error;                                                    \
    if (!(inst->state & (mask))) {                                                         \
        log_message(inst, fmi3Error, "%s: illegal call sequence (state %s)", function,     \
                    state_name(inst->state));                                              \
        return fail(inst);                                                                 \
    }

#define CHECK_POINTER(inst, function, p)                                                   \
    do {                                                                                   \
        if ((p) == NULL) {                                                                 \
            log_message(inst, fmi3Error, "%s: NULL argument %s", function, #p);            \
            return fail(inst);                                                             \
        }                                                                                  \
    } while (0)

static fmi3Status model_result(Inst *inst, const char *function, fmi3ValueReference vr,
                               ModelStatus status) {
    switch (status) {
    case MODEL_OK: return fmi3OK;
    case MODEL_UNKNOWN_VR:
        log_message(inst, fmi3Error, "%s: not allowed for value reference %u (no such variable)",
                    function, vr);
        break;
    case MODEL_NOT_SETTABLE:
        log_message(inst, fmi3Error, "%s: value reference %u cannot be set in state %s",
                    function, vr, state_name(inst->state));
        break;
    case MODEL_BAD_VALUE:
        log_message(inst, fmi3Error, "%s: the value for value reference %u is out of range",
                    function, vr);
        break;
    }
    return fail(inst);
}

static ModelPhase phase(const Inst *inst) {
    return inst->state & (EVENT_MODE | CONTINUOUS_TIME | STEP_MODE | TERMINATED) ? MODEL_STEPPING
                                                                                   : MODEL_SETUP;
}

/* ---- instances ------------------------------------------------------------------------ */

const char *fmi3GetVersion(void) { return "3.0"; }

static Inst *instantiate(fmi3String name, fmi3String token, fmi3Boolean logging,
                         fmi3InstanceEnvironment env, fmi3LogMessageCallback logger,
                         int model_exchange, const char *function) {
    Inst probe = {.logger = logger, .env = env, .logging = 1};
    snprintf(probe.name, sizeof probe.name, "%s", name ? name : "?");
    if (name == NULL || token == NULL) {
        log_message(&probe, fmi3Error, "%s: no instance name or instantiation token", function);
        return NULL;
    }
    if (strcmp(token, MODEL_GUID) != 0) {
        log_message(&probe, fmi3Error, "%s: wrong instantiation token \"%s\", expected \"%s\"",
                    function, token, MODEL_GUID);
        return NULL;
    }
    Inst *inst = calloc(1, sizeof(Inst));
    void *model = calloc(1, MODEL_DATA_SIZE);
    if (inst == NULL || model == NULL) {
        free(inst);
        free(model);
        return NULL;
    }
    *inst = probe;
    inst->model = model;
    inst->logging = logging;
    inst->state = INSTANTIATED;
    inst->model_exchange = model_exchange;
    model_reset(model);
    return inst;
}

fmi3Instance fmi3InstantiateCoSimulation(
    fmi3String name, fmi3String token, fmi3String resources, fmi3Boolean visible,
    fmi3Boolean logging, fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
    const fmi3ValueReference required[], size_t nRequired, fmi3InstanceEnvironment env,
    fmi3LogMessageCallback logger, fmi3IntermediateUpdateCallback intermediate) {
    (void)resources, (void)visible, (void)earlyReturnAllowed, (void)required, (void)intermediate;
    const char *function = "fmi3InstantiateCoSimulation";
    if (eventModeUsed || nRequired > 0) {
        if (logger != NULL)
            logger(env, fmi3Error, "logAll",
                   "fmi3InstantiateCoSimulation: this FMU has no event mode and no "
                   "intermediate variables");
        return NULL;
    }
    return instantiate(name, token, logging, env, logger, 0, function);
}

#ifdef MODEL_EXCHANGE
fmi3Instance fmi3InstantiateModelExchange(fmi3String name, fmi3String token,
                                          fmi3String resources, fmi3Boolean visible,
                                          fmi3Boolean logging, fmi3InstanceEnvironment env,
                                          fmi3LogMessageCallback logger) {
    (void)resources, (void)visible;
    return instantiate(name, token, logging, env, logger, 1, "fmi3InstantiateModelExchange");
}
#else
fmi3Instance fmi3InstantiateModelExchange(fmi3String name, fmi3String token,
                                          fmi3String resources, fmi3Boolean visible,
                                          fmi3Boolean logging, fmi3InstanceEnvironment env,
                                          fmi3LogMessageCallback logger) {
    (void)name, (void)token, (void)resources, (void)visible, (void)logging;
    if (logger != NULL)
        logger(env, fmi3Error, "logAll", "fmi3InstantiateModelExchange: not offered by this FMU");
    return NULL;
}
#endif

fmi3Instance fmi3InstantiateScheduledExecution(
    fmi3String name, fmi3String token, fmi3String resources, fmi3Boolean visible,
    fmi3Boolean logging, fmi3InstanceEnvironment env, fmi3LogMessageCallback logger,
    fmi3ClockUpdateCallback clockUpdate, fmi3LockPreemptionCallback lock,
    fmi3UnlockPreemptionCallback unlock) {
    (void)name, (void)token, (void)resources, (void)visible, (void)logging;
    (void)clockUpdate, (void)lock, (void)unlock;
    if (logger != NULL)
        logger(env, fmi3Error, "logAll",
               "fmi3InstantiateScheduledExecution: not offered by this FMU");
    return NULL;
}

void fmi3FreeInstance(fmi3Instance c) {
    Inst *inst = c;
    if (inst == NULL) return;
    free(inst->model);
    free(inst);
}

fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean on, size_t n, const fmi3String cats[]) {
    GUARD(c, "fmi3SetDebugLogging", ANY_STATE);
    if (n > 0 && cats == NULL) return fail(inst);
    for (size_t i = 0; i < n; i++) {
        if (cats[i] == NULL || strcmp(cats[i], "logAll") != 0) {
            log_message(inst, fmi3Error, "fmi3SetDebugLogging: unknown log category \"%s\"",
                        cats[i] ? cats[i] : "(null)");
            return fail(inst);
        }
    }
    inst->logging = on;
    return fmi3OK;
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean tolDefined, fmi3Float64 tol,
                                       fmi3Float64 start, fmi3Boolean stopDefined,
                                       fmi3Float64 stop) {
    GUARD(c, "fmi3EnterInitializationMode", INSTANTIATED);
    (void)tolDefined, (void)tol;
    if (stopDefined && stop < start) {
        log_message(inst, fmi3Error, "fmi3EnterInitializationMode: stop time %g before start time %g",
                    stop, start);
        return fail(inst);
    }
    inst->time = start;
    inst->state = INITIALIZATION;
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance c) {
    GUARD(c, "fmi3ExitInitializationMode", INITIALIZATION);
    inst->state = inst->model_exchange ? EVENT_MODE : STEP_MODE;
    return fmi3OK;
}

fmi3Status fmi3Terminate(fmi3Instance c) {
    GUARD(c, "fmi3Terminate", MASK_TERMINATE);
    inst->state = TERMINATED;
    return fmi3OK;
}

fmi3Status fmi3Reset(fmi3Instance c) {
    GUARD(c, "fmi3Reset", ANY_STATE);
    inst->state = INSTANTIATED;
    inst->time = 0.0;
    model_reset(inst->model);
    return fmi3OK;
}

/* ---- values --------------------------------------------------------------------------- */

static unsigned space_of(fmi3ValueReference vr) { return vr / SPACE_SIZE; }
static unsigned model_vr(fmi3ValueReference vr) { return vr % SPACE_SIZE; }

/* Refuses a value reference outside `space`, and NULL arrays. */
static fmi3Status check_call(Inst *inst, const char *function, const fmi3ValueReference vr[],
                             size_t nvr, const void *values, unsigned space) {
    if (nvr > 0 && (vr == NULL || values == NULL)) {
        log_message(inst, fmi3Error, "%s: NULL array with nValueReferences = %zu", function, nvr);
        return fail(inst);
    }
    for (size_t i = 0; i < nvr; i++) {
        if (space_of(vr[i]) != space) {
            log_message(inst, fmi3Error, "%s: value reference %u is not a variable of this type",
                        function, vr[i]);
            return fail(inst);
        }
    }
    return fmi3OK;
}

/* Refuses nValues unequal to the variables' element count. */
static fmi3Status check_count(Inst *inst, const char *function, const fmi3ValueReference vr[],
                              size_t nvr, size_t nValues, int real) {
    size_t total = 0;
    for (size_t i = 0; i < nvr; i++) total += real ? model_real_elements(model_vr(vr[i])) : 1;
    if (total != nValues) {
        log_message(inst, fmi3Error, "%s: nValues = %zu, the variables have %zu values", function,
                    nValues, total);
        return fail(inst);
    }
    return fmi3OK;
}

#define CHECKS(function, space, values, real)                                              \
    if (check_call(inst, function, vr, nvr, values, space) != fmi3OK) return fmi3Error;    \
    if (check_count(inst, function, vr, nvr, nValues, real) != fmi3OK) return fmi3Error;

/* fmi3GetFloat64/32: every element of each (array) variable in turn. */
#define REAL_ACCESS(TYPE, NAME, SPACE)                                                     \
    fmi3Status fmi3Get##NAME(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,    \
                             TYPE values[], size_t nValues) {                              \
        GUARD(c, "fmi3Get" #NAME, MASK_GET);                                               \
        CHECKS("fmi3Get" #NAME, SPACE, values, 1);                                         \
        size_t k = 0;                                                                      \
        for (size_t i = 0; i < nvr; i++) {                                                 \
            unsigned v = model_vr(vr[i]);                                                  \
            for (size_t e = 0; e < model_real_elements(v); e++) {                          \
                double x;                                                                  \
                ModelStatus s = model_get_real(inst->model, inst->time, v + e, &x);        \
                if (s != MODEL_OK) return model_result(inst, "fmi3Get" #NAME, vr[i], s);   \
                values[k++] = (TYPE)x;                                                     \
            }                                                                              \
        }                                                                                  \
        return fmi3OK;                                                                     \
    }                                                                                      \
    fmi3Status fmi3Set##NAME(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,    \
                             const TYPE values[], size_t nValues) {                        \
        GUARD(c, "fmi3Set" #NAME, MASK_SET_FLOAT);                                         \
        CHECKS("fmi3Set" #NAME, SPACE, values, 1);                                         \
        size_t k = 0;                                                                      \
        for (size_t i = 0; i < nvr; i++) {                                                 \
            unsigned v = model_vr(vr[i]);                                                  \
            for (size_t e = 0; e < model_real_elements(v); e++) {                          \
                ModelStatus s = model_set_real(inst->model, phase(inst), v + e, values[k++]); \
                if (s != MODEL_OK) return model_result(inst, "fmi3Set" #NAME, vr[i], s);   \
            }                                                                              \
        }                                                                                  \
        return fmi3OK;                                                                     \
    }

REAL_ACCESS(fmi3Float64, Float64, SPACE_FLOAT64)
REAL_ACCESS(fmi3Float32, Float32, SPACE_FLOAT32)

/* The integer types through the model's int: a value outside int is out of range. */
#define INTEGER_ACCESS(TYPE, NAME, SPACE, LOW, HIGH)                                       \
    fmi3Status fmi3Get##NAME(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,    \
                             TYPE values[], size_t nValues) {                              \
        GUARD(c, "fmi3Get" #NAME, MASK_GET);                                               \
        CHECKS("fmi3Get" #NAME, SPACE, values, 0);                                         \
        for (size_t i = 0; i < nvr; i++) {                                                 \
            int x;                                                                         \
            ModelStatus s = model_get_integer(inst->model, model_vr(vr[i]), &x);           \
            if (s != MODEL_OK) return model_result(inst, "fmi3Get" #NAME, vr[i], s);       \
            values[i] = (TYPE)x;                                                           \
        }                                                                                  \
        return fmi3OK;                                                                     \
    }                                                                                      \
    fmi3Status fmi3Set##NAME(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,    \
                             const TYPE values[], size_t nValues) {                        \
        GUARD(c, "fmi3Set" #NAME, MASK_SET_DISCRETE);                                      \
        CHECKS("fmi3Set" #NAME, SPACE, values, 0);                                         \
        for (size_t i = 0; i < nvr; i++) {                                                 \
            if ((double)values[i] < (double)(LOW) || (double)values[i] > (double)(HIGH))   \
                return model_result(inst, "fmi3Set" #NAME, vr[i], MODEL_BAD_VALUE);        \
            ModelStatus s =                                                                \
                model_set_integer(inst->model, phase(inst), model_vr(vr[i]), (int)values[i]); \
            if (s != MODEL_OK) return model_result(inst, "fmi3Set" #NAME, vr[i], s);       \
        }                                                                                  \
        return fmi3OK;                                                                     \
    }

INTEGER_ACCESS(fmi3Int8, Int8, SPACE_INT8, INT8_MIN, INT8_MAX)
INTEGER_ACCESS(fmi3UInt8, UInt8, SPACE_UINT8, 0, UINT8_MAX)
INTEGER_ACCESS(fmi3Int16, Int16, SPACE_INT16, INT16_MIN, INT16_MAX)
INTEGER_ACCESS(fmi3UInt16, UInt16, SPACE_UINT16, 0, UINT16_MAX)
INTEGER_ACCESS(fmi3Int32, Int32, SPACE_INT32, INT32_MIN, INT32_MAX)
INTEGER_ACCESS(fmi3UInt32, UInt32, SPACE_UINT32, 0, INT32_MAX)
INTEGER_ACCESS(fmi3Int64, Int64, SPACE_INT64, INT32_MIN, INT32_MAX)
INTEGER_ACCESS(fmi3UInt64, UInt64, SPACE_UINT64, 0, INT32_MAX)

fmi3Status fmi3GetBoolean(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                          fmi3Boolean values[], size_t nValues) {
    GUARD(c, "fmi3GetBoolean", MASK_GET);
    CHECKS("fmi3GetBoolean", SPACE_BOOLEAN, values, 0);
    for (size_t i = 0; i < nvr; i++) {
        int x;
        ModelStatus s = model_get_boolean(inst->model, model_vr(vr[i]), &x);
        if (s != MODEL_OK) return model_result(inst, "fmi3GetBoolean", vr[i], s);
        values[i] = x != 0;
    }
    return fmi3OK;
}

fmi3Status fmi3SetBoolean(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                          const fmi3Boolean values[], size_t nValues) {
    GUARD(c, "fmi3SetBoolean", MASK_SET_DISCRETE);
    CHECKS("fmi3SetBoolean", SPACE_BOOLEAN, values, 0);
    for (size_t i = 0; i < nvr; i++) {
        ModelStatus s = model_set_boolean(inst->model, phase(inst), model_vr(vr[i]), values[i]);
        if (s != MODEL_OK) return model_result(inst, "fmi3SetBoolean", vr[i], s);
    }
    return fmi3OK;
}

fmi3Status fmi3GetString(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                         fmi3String values[], size_t nValues) {
    GUARD(c, "fmi3GetString", MASK_GET);
    CHECKS("fmi3GetString", SPACE_STRING, values, 0);
    for (size_t i = 0; i < nvr; i++) {
        ModelStatus s = model_get_string(inst->model, model_vr(vr[i]), &values[i]);
        if (s != MODEL_OK) return model_result(inst, "fmi3GetString", vr[i], s);
    }
    return fmi3OK;
}

fmi3Status fmi3SetString(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                         const fmi3String values[], size_t nValues) {
    GUARD(c, "fmi3SetString", MASK_SET_DISCRETE);
    CHECKS("fmi3SetString", SPACE_STRING, values, 0);
    for (size_t i = 0; i < nvr; i++) {
        if (values[i] == NULL) {
            log_message(inst, fmi3Error, "fmi3SetString: NULL string for value reference %u", vr[i]);
            return fail(inst);
        }
        ModelStatus s = model_set_string(inst->model, phase(inst), model_vr(vr[i]), values[i]);
        if (s != MODEL_OK) return model_result(inst, "fmi3SetString", vr[i], s);
    }
    return fmi3OK;
}

fmi3Status fmi3GetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                         size_t valueSizes[], fmi3Binary values[], size_t nValues) {
    GUARD(c, "fmi3GetBinary", MASK_GET);
    CHECKS("fmi3GetBinary", SPACE_BINARY, values, 0);
    CHECK_POINTER(inst, "fmi3GetBinary", valueSizes);
    for (size_t i = 0; i < nvr; i++) {
        ModelStatus s = model_get_binary(inst->model, model_vr(vr[i]), &values[i], &valueSizes[i]);
        if (s != MODEL_OK) return model_result(inst, "fmi3GetBinary", vr[i], s);
    }
    return fmi3OK;
}

fmi3Status fmi3SetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                         const size_t valueSizes[], const fmi3Binary values[], size_t nValues) {
    GUARD(c, "fmi3SetBinary", MASK_SET_DISCRETE);
    CHECKS("fmi3SetBinary", SPACE_BINARY, values, 0);
    CHECK_POINTER(inst, "fmi3SetBinary", valueSizes);
    for (size_t i = 0; i < nvr; i++) {
        if (values[i] == NULL && valueSizes[i] > 0) {
            log_message(inst, fmi3Error, "fmi3SetBinary: NULL value of %zu bytes for value reference %u",
                        valueSizes[i], vr[i]);
            return fail(inst);
        }
        ModelStatus s =
            model_set_binary(inst->model, phase(inst), model_vr(vr[i]), values[i], valueSizes[i]);
        if (s != MODEL_OK) return model_result(inst, "fmi3SetBinary", vr[i], s);
    }
    return fmi3OK;
}

/* ---- what these FMUs do not offer ----------------------------------------------------- */

static fmi3Status unsupported(fmi3Instance c, const char *function) {
    GUARD(c, function, ANY_STATE);
    log_message(inst, fmi3Error, "%s is not supported by this FMU", function);
    return fail(inst);
}

#define UNSUPPORTED(NAME, ...)                                                             \
    fmi3Status NAME(fmi3Instance c, __VA_ARGS__) { return unsupported(c, #NAME); }

/* The arguments are unused: the macro names them only to match the standard's signatures. */
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-parameter"
UNSUPPORTED(fmi3GetClock, const fmi3ValueReference vr[], size_t nvr, fmi3Clock values[])
UNSUPPORTED(fmi3SetClock, const fmi3ValueReference vr[], size_t nvr, const fmi3Clock values[])
UNSUPPORTED(fmi3GetNumberOfVariableDependencies, fmi3ValueReference vr, size_t *n)
UNSUPPORTED(fmi3GetVariableDependencies, fmi3ValueReference dependent, size_t elementIndices[],
            fmi3ValueReference independents[], size_t independentIndices[],
            fmi3DependencyKind kinds[], size_t n)
UNSUPPORTED(fmi3GetFMUState, fmi3FMUState *state)
UNSUPPORTED(fmi3SetFMUState, fmi3FMUState state)
UNSUPPORTED(fmi3FreeFMUState, fmi3FMUState *state)
UNSUPPORTED(fmi3SerializedFMUStateSize, fmi3FMUState state, size_t *size)
UNSUPPORTED(fmi3SerializeFMUState, fmi3FMUState state, fmi3Byte bytes[], size_t size)
UNSUPPORTED(fmi3DeserializeFMUState, const fmi3Byte bytes[], size_t size, fmi3FMUState *state)
UNSUPPORTED(fmi3GetDirectionalDerivative, const fmi3ValueReference unknowns[], size_t nUnknowns,
            const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
            size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity)
UNSUPPORTED(fmi3GetAdjointDerivative, const fmi3ValueReference unknowns[], size_t nUnknowns,
            const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
            size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity)
UNSUPPORTED(fmi3GetIntervalDecimal, const fmi3ValueReference vr[], size_t nvr,
            fmi3Float64 intervals[], fmi3IntervalQualifier qualifiers[])
UNSUPPORTED(fmi3GetIntervalFraction, const fmi3ValueReference vr[], size_t nvr,
            fmi3UInt64 counters[], fmi3UInt64 resolutions[], fmi3IntervalQualifier qualifiers[])
UNSUPPORTED(fmi3GetShiftDecimal, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 shifts[])
UNSUPPORTED(fmi3GetShiftFraction, const fmi3ValueReference vr[], size_t nvr,
            fmi3UInt64 counters[], fmi3UInt64 resolutions[])
UNSUPPORTED(fmi3SetIntervalDecimal, const fmi3ValueReference vr[], size_t nvr,
            const fmi3Float64 intervals[])
UNSUPPORTED(fmi3SetIntervalFraction, const fmi3ValueReference vr[], size_t nvr,
            const fmi3UInt64 counters[], const fmi3UInt64 resolutions[])
UNSUPPORTED(fmi3SetShiftDecimal, const fmi3ValueReference vr[], size_t nvr,
            const fmi3Float64 shifts[])
UNSUPPORTED(fmi3SetShiftFraction, const fmi3ValueReference vr[], size_t nvr,
            const fmi3UInt64 counters[], const fmi3UInt64 resolutions[])
UNSUPPORTED(fmi3GetOutputDerivatives, const fmi3ValueReference vr[], size_t nvr,
            const fmi3Int32 orders[], fmi3Float64 values[], size_t nValues)
UNSUPPORTED(fmi3ActivateModelPartition, fmi3ValueReference clock, fmi3Float64 time)
#pragma GCC diagnostic pop

fmi3Status fmi3EnterConfigurationMode(fmi3Instance c) {
    return unsupported(c, "fmi3EnterConfigurationMode");
}
fmi3Status fmi3ExitConfigurationMode(fmi3Instance c) {
    return unsupported(c, "fmi3ExitConfigurationMode");
}
fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance c) {
    return unsupported(c, "fmi3EvaluateDiscreteStates");
}
fmi3Status fmi3EnterStepMode(fmi3Instance c) { return unsupported(c, "fmi3EnterStepMode"); }

/* ---- Co-Simulation -------------------------------------------------------------------- */

fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h, fmi3Boolean noSetPrior,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation,
                      fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime) {
    GUARD(c, "fmi3DoStep", STEP_MODE);
    (void)noSetPrior;
    CHECK_POINTER(inst, "fmi3DoStep", eventHandlingNeeded);
    CHECK_POINTER(inst, "fmi3DoStep", terminateSimulation);
    CHECK_POINTER(inst, "fmi3DoStep", earlyReturn);
    CHECK_POINTER(inst, "fmi3DoStep", lastSuccessfulTime);
    if (!(h > 0.0)) {
        log_message(inst, fmi3Error, "fmi3DoStep: step size %g must be positive", h);
        return fail(inst);
    }
    double tolerance = 1e-9 * (1.0 + fabs(inst->time));
    if (t < inst->time - tolerance || t > inst->time + tolerance) {
        log_message(inst, fmi3Error, "fmi3DoStep: current time %.17g, expected %.17g", t,
                    inst->time);
        return fail(inst);
    }
    const char *why = model_do_step(inst->model, t, h);
    *eventHandlingNeeded = fmi3False;
    *earlyReturn = fmi3False;
    if (why != NULL) {
        log_message(inst, fmi3Error, "fmi3DoStep from t = %g: %s", t, why);
        *terminateSimulation = fmi3True;
        *lastSuccessfulTime = inst->time;
        return fail(inst);
    }
    inst->time = t + h;
    *terminateSimulation = fmi3False;
    *lastSuccessfulTime = inst->time;
    return fmi3OK;
}

/* ---- Model Exchange (FMI 3.0 §3) ------------------------------------------------------ */

fmi3Status fmi3EnterEventMode(fmi3Instance c) {
    GUARD(c, "fmi3EnterEventMode", CONTINUOUS_TIME);
    inst->state = EVENT_MODE;
    return fmi3OK;
}

#ifdef MODEL_EXCHANGE
#define NX MODEL_NX
#define NZ MODEL_NZ
#else
#define NX 0
#define NZ 0
#endif

static fmi3Status check_vector(Inst *inst, const char *function, const void *v, size_t n,
                               size_t expected) {
    if (n != expected || (n > 0 && v == NULL)) {
        log_message(inst, fmi3Error, "%s: %zu values for %zu", function, n, expected);
        return fail(inst);
    }
    return fmi3OK;
}

#define VECTOR(function, v, n, expected)                                                   \
    if (check_vector(inst, function, v, n, expected) != fmi3OK) return fmi3Error;

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance c, fmi3Boolean *needUpdate,
                                    fmi3Boolean *terminateSimulation,
                                    fmi3Boolean *nominalsChanged, fmi3Boolean *valuesChanged,
                                    fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime) {
    GUARD(c, "fmi3UpdateDiscreteStates", EVENT_MODE);
    CHECK_POINTER(inst, "fmi3UpdateDiscreteStates", needUpdate);
    CHECK_POINTER(inst, "fmi3UpdateDiscreteStates", terminateSimulation);
    CHECK_POINTER(inst, "fmi3UpdateDiscreteStates", nominalsChanged);
    CHECK_POINTER(inst, "fmi3UpdateDiscreteStates", valuesChanged);
    CHECK_POINTER(inst, "fmi3UpdateDiscreteStates", nextEventTimeDefined);
    CHECK_POINTER(inst, "fmi3UpdateDiscreteStates", nextEventTime);
    int changed = 0, terminate = 0;
    double next = INFINITY;
#ifdef MODEL_EXCHANGE
    model_event(inst->model, inst->time, &changed, &next, &terminate);
#endif
    *needUpdate = fmi3False;
    *terminateSimulation = terminate ? fmi3True : fmi3False;
    *nominalsChanged = fmi3False;
    *valuesChanged = changed ? fmi3True : fmi3False;
    *nextEventTimeDefined = isfinite(next) ? fmi3True : fmi3False;
    *nextEventTime = isfinite(next) ? next : 0.0;
    return fmi3OK;
}

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance c) {
    GUARD(c, "fmi3EnterContinuousTimeMode", EVENT_MODE);
    inst->state = CONTINUOUS_TIME;
    return fmi3OK;
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance c, fmi3Boolean noSetPrior,
                                       fmi3Boolean *enterEventMode,
                                       fmi3Boolean *terminateSimulation) {
    GUARD(c, "fmi3CompletedIntegratorStep", CONTINUOUS_TIME);
    (void)noSetPrior;
    CHECK_POINTER(inst, "fmi3CompletedIntegratorStep", enterEventMode);
    CHECK_POINTER(inst, "fmi3CompletedIntegratorStep", terminateSimulation);
    *enterEventMode = fmi3False;
    *terminateSimulation = fmi3False;
    return fmi3OK;
}

fmi3Status fmi3SetTime(fmi3Instance c, fmi3Float64 t) {
    GUARD(c, "fmi3SetTime", EVENT_MODE | CONTINUOUS_TIME);
    inst->time = t;
    return fmi3OK;
}

fmi3Status fmi3SetContinuousStates(fmi3Instance c, const fmi3Float64 x[], size_t nx) {
    GUARD(c, "fmi3SetContinuousStates", CONTINUOUS_TIME);
    VECTOR("fmi3SetContinuousStates", x, nx, NX);
#ifdef MODEL_EXCHANGE
    model_set_states(inst->model, x);
#endif
    return fmi3OK;
}

fmi3Status fmi3GetContinuousStates(fmi3Instance c, fmi3Float64 x[], size_t nx) {
    GUARD(c, "fmi3GetContinuousStates", MASK_MODEL_EQUATIONS);
    VECTOR("fmi3GetContinuousStates", x, nx, NX);
#ifdef MODEL_EXCHANGE
    model_get_states(inst->model, x);
#endif
    return fmi3OK;
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance c, fmi3Float64 x[], size_t nx) {
    GUARD(c, "fmi3GetNominalsOfContinuousStates", MASK_MODEL_EQUATIONS);
    VECTOR("fmi3GetNominalsOfContinuousStates", x, nx, NX);
    for (size_t i = 0; i < nx; i++) x[i] = 1.0;
    return fmi3OK;
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance c, fmi3Float64 dx[], size_t nx) {
    GUARD(c, "fmi3GetContinuousStateDerivatives", MASK_MODEL_EQUATIONS);
    VECTOR("fmi3GetContinuousStateDerivatives", dx, nx, NX);
#ifdef MODEL_EXCHANGE
    model_derivatives(inst->model, inst->time, dx);
#endif
    return fmi3OK;
}

fmi3Status fmi3GetEventIndicators(fmi3Instance c, fmi3Float64 z[], size_t nz) {
    GUARD(c, "fmi3GetEventIndicators", MASK_MODEL_EQUATIONS);
    VECTOR("fmi3GetEventIndicators", z, nz, NZ);
#ifdef MODEL_EXCHANGE
    model_indicators(inst->model, inst->time, z);
#endif
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance c, size_t *n) {
    GUARD(c, "fmi3GetNumberOfContinuousStates", ANY_STATE);
    CHECK_POINTER(inst, "fmi3GetNumberOfContinuousStates", n);
    *n = NX;
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance c, size_t *n) {
    GUARD(c, "fmi3GetNumberOfEventIndicators", ANY_STATE);
    CHECK_POINTER(inst, "fmi3GetNumberOfEventIndicators", n);
    *n = NZ;
    return fmi3OK;
}
