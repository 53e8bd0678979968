/*
 * The FMI 2.0 types and callback structure of fmi2TypesPlatform.h / fmi2FunctionTypes.h
 * that the C test FMUs of every crate need, declared once (test_support::compile_c_library
 * puts this folder on the include path).
 */
#ifndef TEST_SUPPORT_FMI2_TYPES_H
#define TEST_SUPPORT_FMI2_TYPES_H

#include <stddef.h>

typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
#define fmi2True 1
#define fmi2False 0
typedef char fmi2Char;
typedef const fmi2Char *fmi2String;
typedef char fmi2Byte;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef enum {
    fmi2DoStepStatus,
    fmi2PendingStatus,
    fmi2LastSuccessfulTime,
    fmi2Terminated
} fmi2StatusKind;
typedef struct {
    fmi2Boolean newDiscreteStatesNeeded;
    fmi2Boolean terminateSimulation;
    fmi2Boolean nominalsOfContinuousStatesChanged;
    fmi2Boolean valuesOfContinuousStatesChanged;
    fmi2Boolean nextEventTimeDefined;
    fmi2Real nextEventTime;
} fmi2EventInfo;
typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String,
                                   fmi2String, ...);
typedef struct {
    const fmi2CallbackLogger logger;
    void *(*const allocateMemory)(size_t, size_t);
    void (*const freeMemory)(void *);
    void (*const stepFinished)(fmi2ComponentEnvironment, fmi2Status);
    const fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

#endif
