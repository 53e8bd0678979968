/*
 * The FMI 2.0 co-simulation entry points of the reference-shaped test FMUs, written once;
 * each model folder supplies model.c (see model.h). Compiled at test time with one model:
 *
 *     cc -shared -fPIC -I ../../../test-support/c -I tests/c/reference tests/c/reference/fmu_base.c tests/c/reference/model_defaults.c <Model>/model.c
 *
 * Every entry point first checks that it may be called in the current state (one bit mask
 * per function, one guard), then its pointers; a refused call is a logged fmi2Error. An
 * error puts the instance into the error state, where only fmi2Reset and fmi2FreeInstance
 * (and the getters) are allowed. FMU states, directional derivatives and input/output
 * derivatives are not supported (the model descriptions say so): they return fmi2Error.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model.h"

#include "fmi2_types.h"

/* The states of FMI 2.0 §4.2.4, one bit each. */
enum {
    INSTANTIATED = 1 << 0,
    INITIALIZATION = 1 << 1,
    STEP_COMPLETE = 1 << 2,
    TERMINATED = 1 << 3,
    ERROR = 1 << 4,
    /* Model Exchange (FMI 2.0 §3.2.3). */
    EVENT_MODE = 1 << 5,
    CONTINUOUS_TIME = 1 << 6
};
#define ANY_STATE                                                                          \
    (INSTANTIATED | INITIALIZATION | STEP_COMPLETE | TERMINATED | ERROR | EVENT_MODE |     \
     CONTINUOUS_TIME)
#define MASK_GET ANY_STATE
#define MASK_SET (INSTANTIATED | INITIALIZATION | STEP_COMPLETE | EVENT_MODE | CONTINUOUS_TIME)
/* Integer, Boolean and String variables are discrete: not set in continuous-time mode. */
#define MASK_SET_DISCRETE (INSTANTIATED | INITIALIZATION | STEP_COMPLETE | EVENT_MODE)
#define MASK_SETUP INSTANTIATED
#define MASK_ENTER_INIT INSTANTIATED
#define MASK_EXIT_INIT INITIALIZATION
#define MASK_DO_STEP STEP_COMPLETE
#define MASK_TERMINATE (STEP_COMPLETE | EVENT_MODE | CONTINUOUS_TIME)
#define MASK_RESET ANY_STATE

typedef struct {
    const fmi2CallbackFunctions *cb;
    char name[64];
    int logging;
    int state;
    double time;
    void *model;
    int model_exchange;
} Inst;

static const char *state_name(int state) {
    switch (state) {
    case INSTANTIATED: return "instantiated";
    case INITIALIZATION: return "initializationMode";
    case STEP_COMPLETE: return "stepComplete";
    case TERMINATED: return "terminated";
    case EVENT_MODE: return "eventMode";
    case CONTINUOUS_TIME: return "continuousTimeMode";
    default: return "error";
    }
}

#define LOG(inst, status, ...)                                                             \
    do {                                                                                   \
        if ((inst)->logging || (status) >= fmi2Error)                                      \
            (inst)->cb->logger((inst)->cb->componentEnvironment, (inst)->name, (status),   \
                               "logAll", __VA_ARGS__);                                     \
    } while (0)

static fmi2Status fail(Inst *inst) {
    inst->state = ERROR;
    return fmi2Error;
}

/* The guard at the top of every entry point. */
#define GUARD(c, function, mask)                                                           \
    Inst *inst = (c);                                                                      \
    if (inst == NULL) return fmi2Error;                                                    \
    if (!(inst->state & (mask))) {                                                         \
        LOG(inst, fmi2Error, "%s: illegal call sequence (state %s)", function,             \
            state_name(inst->state));                                                      \
        return fail(inst);                                                                 \
    }

#define CHECK_ARRAYS(inst, function, vr, nvr, value)                                       \
    do {                                                                                   \
        if ((nvr) > 0 && ((vr) == NULL || (value) == NULL)) {                              \
            LOG(inst, fmi2Error, "%s: NULL array with nvr = %zu", function, (size_t)(nvr)); \
            return fail(inst);                                                             \
        }                                                                                  \
    } while (0)

static fmi2Status model_result(Inst *inst, const char *function, fmi2ValueReference vr,
                               ModelStatus status) {
    switch (status) {
    case MODEL_OK: return fmi2OK;
    case MODEL_UNKNOWN_VR:
        LOG(inst, fmi2Error, "%s: not allowed for value reference %u (no such variable)",
            function, vr);
        break;
    case MODEL_NOT_SETTABLE:
        LOG(inst, fmi2Error, "%s: value reference %u cannot be set in state %s", function, vr,
            state_name(inst->state));
        break;
    case MODEL_BAD_VALUE:
        LOG(inst, fmi2Error, "%s: the value for value reference %u is out of range", function,
            vr);
        break;
    }
    return fail(inst);
}

static ModelPhase phase(const Inst *inst) {
    return inst->state & (STEP_COMPLETE | EVENT_MODE | CONTINUOUS_TIME) ? MODEL_STEPPING
                                                                         : MODEL_SETUP;
}

const char *fmi2GetTypesPlatform(void) { return "default"; }
const char *fmi2GetVersion(void) { return "2.0"; }

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid,
                              fmi2String resources, const fmi2CallbackFunctions *cb,
                              fmi2Boolean visible, fmi2Boolean logging) {
    (void)visible;
    (void)resources;
    if (cb == NULL || cb->logger == NULL || cb->allocateMemory == NULL || cb->freeMemory == NULL)
        return NULL;
#ifdef MODEL_EXCHANGE
    int type_ok = type == fmi2CoSimulation || type == fmi2ModelExchange;
#else
    int type_ok = type == fmi2CoSimulation;
#endif
    if (name == NULL || guid == NULL || !type_ok) {
        cb->logger(cb->componentEnvironment, name ? name : "?", fmi2Error, "logAll",
                   "fmi2Instantiate: this FMU does not offer that interface, or no name or GUID");
        return NULL;
    }
    if (strcmp(guid, MODEL_GUID) != 0) {
        cb->logger(cb->componentEnvironment, name, fmi2Error, "logAll",
                   "fmi2Instantiate: wrong GUID \"%s\", expected \"%s\"", guid, MODEL_GUID);
        return NULL;
    }
    Inst *inst = cb->allocateMemory(1, sizeof(Inst));
    if (inst == NULL) return NULL;
    inst->model = cb->allocateMemory(1, MODEL_DATA_SIZE);
    if (inst->model == NULL) {
        cb->freeMemory(inst);
        return NULL;
    }
    inst->cb = cb;
    snprintf(inst->name, sizeof inst->name, "%s", name);
    inst->logging = logging;
    inst->state = INSTANTIATED;
    inst->time = 0.0;
    inst->model_exchange = type == fmi2ModelExchange;
    model_reset(inst->model);
    return inst;
}

void fmi2FreeInstance(fmi2Component c) {
    Inst *inst = c;
    if (inst == NULL) return;
    inst->cb->freeMemory(inst->model);
    inst->cb->freeMemory(inst);
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) {
    GUARD(c, "fmi2SetDebugLogging", ANY_STATE);
    if (n > 0 && cats == NULL) return fail(inst);
    for (size_t i = 0; i < n; i++) {
        if (cats[i] == NULL || strcmp(cats[i], "logAll") != 0) {
            LOG(inst, fmi2Error, "fmi2SetDebugLogging: unknown log category \"%s\"",
                cats[i] ? cats[i] : "(null)");
            return fail(inst);
        }
    }
    inst->logging = on;
    return fmi2OK;
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDefined, fmi2Real tol,
                               fmi2Real start, fmi2Boolean stopDefined, fmi2Real stop) {
    GUARD(c, "fmi2SetupExperiment", MASK_SETUP);
    (void)tolDefined;
    (void)tol;
    if (stopDefined && stop < start) {
        LOG(inst, fmi2Error, "fmi2SetupExperiment: stop time %g before start time %g", stop, start);
        return fail(inst);
    }
    inst->time = start;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    GUARD(c, "fmi2EnterInitializationMode", MASK_ENTER_INIT);
    inst->state = INITIALIZATION;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    GUARD(c, "fmi2ExitInitializationMode", MASK_EXIT_INIT);
    inst->state = inst->model_exchange ? EVENT_MODE : STEP_COMPLETE;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) {
    GUARD(c, "fmi2Terminate", MASK_TERMINATE);
    inst->state = TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    GUARD(c, "fmi2Reset", MASK_RESET);
    inst->state = INSTANTIATED;
    inst->time = 0.0;
    model_reset(inst->model);
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real v[]) {
    GUARD(c, "fmi2GetReal", MASK_GET);
    CHECK_ARRAYS(inst, "fmi2GetReal", vr, nvr, v);
    for (size_t i = 0; i < nvr; i++) {
        ModelStatus s = model_get_real(inst->model, inst->time, vr[i], &v[i]);
        if (s != MODEL_OK) return model_result(inst, "fmi2GetReal", vr[i], s);
    }
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Integer v[]) {
    GUARD(c, "fmi2GetInteger", MASK_GET);
    CHECK_ARRAYS(inst, "fmi2GetInteger", vr, nvr, v);
    for (size_t i = 0; i < nvr; i++) {
        ModelStatus s = model_get_integer(inst->model, vr[i], &v[i]);
        if (s != MODEL_OK) return model_result(inst, "fmi2GetInteger", vr[i], s);
    }
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Boolean v[]) {
    GUARD(c, "fmi2GetBoolean", MASK_GET);
    CHECK_ARRAYS(inst, "fmi2GetBoolean", vr, nvr, v);
    for (size_t i = 0; i < nvr; i++) {
        ModelStatus s = model_get_boolean(inst->model, vr[i], &v[i]);
        if (s != MODEL_OK) return model_result(inst, "fmi2GetBoolean", vr[i], s);
    }
    return fmi2OK;
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         fmi2String v[]) {
    GUARD(c, "fmi2GetString", MASK_GET);
    CHECK_ARRAYS(inst, "fmi2GetString", vr, nvr, v);
    for (size_t i = 0; i < nvr; i++) {
        ModelStatus s = model_get_string(inst->model, vr[i], &v[i]);
        if (s != MODEL_OK) return model_result(inst, "fmi2GetString", vr[i], s);
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       const fmi2Real v[]) {
    GUARD(c, "fmi2SetReal", MASK_SET);
    CHECK_ARRAYS(inst, "fmi2SetReal", vr, nvr, v);
    for (size_t i = 0; i < nvr; i++) {
        ModelStatus s = model_set_real(inst->model, phase(inst), vr[i], v[i]);
        if (s != MODEL_OK) return model_result(inst, "fmi2SetReal", vr[i], s);
    }
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Integer v[]) {
    GUARD(c, "fmi2SetInteger", MASK_SET_DISCRETE);
    CHECK_ARRAYS(inst, "fmi2SetInteger", vr, nvr, v);
    for (size_t i = 0; i < nvr; i++) {
        ModelStatus s = model_set_integer(inst->model, phase(inst), vr[i], v[i]);
        if (s != MODEL_OK) return model_result(inst, "fmi2SetInteger", vr[i], s);
    }
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Boolean v[]) {
    GUARD(c, "fmi2SetBoolean", MASK_SET_DISCRETE);
    CHECK_ARRAYS(inst, "fmi2SetBoolean", vr, nvr, v);
    for (size_t i = 0; i < nvr; i++) {
        ModelStatus s = model_set_boolean(inst->model, phase(inst), vr[i], v[i]);
        if (s != MODEL_OK) return model_result(inst, "fmi2SetBoolean", vr[i], s);
    }
    return fmi2OK;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         const fmi2String v[]) {
    GUARD(c, "fmi2SetString", MASK_SET_DISCRETE);
    CHECK_ARRAYS(inst, "fmi2SetString", vr, nvr, v);
    for (size_t i = 0; i < nvr; i++) {
        if (v[i] == NULL) {
            LOG(inst, fmi2Error, "fmi2SetString: NULL string for value reference %u", vr[i]);
            return fail(inst);
        }
        ModelStatus s = model_set_string(inst->model, phase(inst), vr[i], v[i]);
        if (s != MODEL_OK) return model_result(inst, "fmi2SetString", vr[i], s);
    }
    return fmi2OK;
}

static fmi2Status unsupported(fmi2Component c, const char *function) {
    GUARD(c, function, ANY_STATE);
    LOG(inst, fmi2Error, "%s is not supported by this FMU", function);
    return fail(inst);
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) {
    (void)state;
    return unsupported(c, "fmi2GetFMUstate");
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    (void)state;
    return unsupported(c, "fmi2SetFMUstate");
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) {
    (void)state;
    return unsupported(c, "fmi2FreeFMUstate");
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size) {
    (void)state;
    (void)size;
    return unsupported(c, "fmi2SerializedFMUstateSize");
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[],
                                 size_t size) {
    (void)state;
    (void)bytes;
    (void)size;
    return unsupported(c, "fmi2SerializeFMUstate");
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size,
                                   fmi2FMUstate *state) {
    (void)bytes;
    (void)size;
    (void)state;
    return unsupported(c, "fmi2DeSerializeFMUstate");
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference unknown[],
                                        size_t nUnknown, const fmi2ValueReference known[],
                                        size_t nKnown, const fmi2Real dvKnown[],
                                        fmi2Real dvUnknown[]) {
    (void)unknown;
    (void)nUnknown;
    (void)known;
    (void)nKnown;
    (void)dvKnown;
    (void)dvUnknown;
    return unsupported(c, "fmi2GetDirectionalDerivative");
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real v[]) {
    (void)vr;
    (void)nvr;
    (void)order;
    (void)v;
    return unsupported(c, "fmi2SetRealInputDerivatives");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                        size_t nvr, const fmi2Integer order[], fmi2Real v[]) {
    (void)vr;
    (void)nvr;
    (void)order;
    (void)v;
    return unsupported(c, "fmi2GetRealOutputDerivatives");
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetPrior) {
    GUARD(c, "fmi2DoStep", MASK_DO_STEP);
    (void)noSetPrior;
    if (!(h > 0.0)) {
        LOG(inst, fmi2Error, "fmi2DoStep: step size %g must be positive", h);
        return fail(inst);
    }
    double tolerance = 1e-9 * (1.0 + (inst->time < 0 ? -inst->time : inst->time));
    if (t < inst->time - tolerance || t > inst->time + tolerance) {
        LOG(inst, fmi2Error, "fmi2DoStep: current time %.17g, expected %.17g", t, inst->time);
        return fail(inst);
    }
    const char *why = model_do_step(inst->model, t, h);
    if (why != NULL) {
        LOG(inst, fmi2Error, "fmi2DoStep from t = %g: %s", t, why);
        return fail(inst);
    }
    inst->time = t + h;
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c) { return unsupported(c, "fmi2CancelStep"); }

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    GUARD(c, "fmi2GetStatus", ANY_STATE);
    if (value == NULL) return fail(inst);
    if (s != fmi2DoStepStatus) return fmi2Discard;
    *value = fmi2OK;
    return fmi2OK;
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    GUARD(c, "fmi2GetRealStatus", ANY_STATE);
    if (value == NULL) return fail(inst);
    if (s != fmi2LastSuccessfulTime) return fmi2Discard;
    *value = inst->time;
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    (void)s;
    (void)value;
    return c == NULL ? fmi2Error : fmi2Discard;
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    GUARD(c, "fmi2GetBooleanStatus", ANY_STATE);
    if (value == NULL) return fail(inst);
    if (s != fmi2Terminated) return fmi2Discard;
    *value = inst->state == TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    (void)s;
    (void)value;
    return c == NULL ? fmi2Error : fmi2Discard;
}

#ifdef MODEL_EXCHANGE
/* Model Exchange (FMI 2.0 §3.2): the model's states, derivatives, indicators and events
 * under the state machine of §3.2.3. */

#define MASK_STATES_GET (INITIALIZATION | EVENT_MODE | CONTINUOUS_TIME | TERMINATED | ERROR)

#define CHECK_VECTOR(inst, function, v, n, expected)                                       \
    do {                                                                                   \
        if ((n) != (expected) || ((n) > 0 && (v) == NULL)) {                               \
            LOG(inst, fmi2Error, "%s: %zu values for %zu", function, (size_t)(n),           \
                (size_t)(expected));                                                       \
            return fail(inst);                                                             \
        }                                                                                  \
    } while (0)

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real t) {
    GUARD(c, "fmi2SetTime", EVENT_MODE | CONTINUOUS_TIME);
    inst->time = t;
    return fmi2OK;
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
    GUARD(c, "fmi2SetContinuousStates", CONTINUOUS_TIME);
    CHECK_VECTOR(inst, "fmi2SetContinuousStates", x, nx, MODEL_NX);
    model_set_states(inst->model, x);
    return fmi2OK;
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
    GUARD(c, "fmi2GetContinuousStates", MASK_STATES_GET);
    CHECK_VECTOR(inst, "fmi2GetContinuousStates", x, nx, MODEL_NX);
    model_get_states(inst->model, x);
    return fmi2OK;
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
    GUARD(c, "fmi2GetNominalsOfContinuousStates", ANY_STATE & ~INSTANTIATED);
    CHECK_VECTOR(inst, "fmi2GetNominalsOfContinuousStates", x, nx, MODEL_NX);
    for (size_t i = 0; i < nx; i++) x[i] = 1.0;
    return fmi2OK;
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t nx) {
    GUARD(c, "fmi2GetDerivatives", MASK_STATES_GET);
    CHECK_VECTOR(inst, "fmi2GetDerivatives", dx, nx, MODEL_NX);
    model_derivatives(inst->model, inst->time, dx);
    return fmi2OK;
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real z[], size_t nz) {
    GUARD(c, "fmi2GetEventIndicators", MASK_STATES_GET);
    CHECK_VECTOR(inst, "fmi2GetEventIndicators", z, nz, MODEL_NZ);
    model_indicators(inst->model, inst->time, z);
    return fmi2OK;
}

fmi2Status fmi2EnterEventMode(fmi2Component c) {
    GUARD(c, "fmi2EnterEventMode", EVENT_MODE | CONTINUOUS_TIME);
    inst->state = EVENT_MODE;
    return fmi2OK;
}

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) {
    GUARD(c, "fmi2NewDiscreteStates", EVENT_MODE);
    if (info == NULL) return fail(inst);
    int changed = 0, terminate = 0;
    double next = INFINITY;
    model_event(inst->model, inst->time, &changed, &next, &terminate);
    info->newDiscreteStatesNeeded = fmi2False;
    info->terminateSimulation = terminate ? fmi2True : fmi2False;
    info->nominalsOfContinuousStatesChanged = fmi2False;
    info->valuesOfContinuousStatesChanged = changed ? fmi2True : fmi2False;
    info->nextEventTimeDefined = isfinite(next) ? fmi2True : fmi2False;
    info->nextEventTime = isfinite(next) ? next : 0.0;
    return fmi2OK;
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) {
    GUARD(c, "fmi2EnterContinuousTimeMode", EVENT_MODE);
    inst->state = CONTINUOUS_TIME;
    return fmi2OK;
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSetPrior,
                                       fmi2Boolean *enterEventMode, fmi2Boolean *terminate) {
    GUARD(c, "fmi2CompletedIntegratorStep", CONTINUOUS_TIME);
    (void)noSetPrior;
    if (enterEventMode == NULL || terminate == NULL) return fail(inst);
    *enterEventMode = fmi2False;
    *terminate = fmi2False;
    return fmi2OK;
}
#endif
