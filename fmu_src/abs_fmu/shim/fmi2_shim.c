/*
 * fmi2_shim.c - the FMI 2.0 binary of every abs-cosim FMU.
 *
 * pythonfmu's FMI library runs the Python slave. It ships in the FMU as
 * binaries/<platform>/<model>-pythonfmu.so; this shim is <model>.so, the
 * library importers load. It forwards every FMI 2.0 call and adds what
 * pythonfmu cannot express:
 *
 *   - Python. pythonfmu's library is not linked to libpython: it works only in
 *     a process that already runs Python (FMPy, libcosimpy). In any other host
 *     the shim loads the Python environment the FMU was built with, recorded in
 *     resources/python-environment.txt (see load_python), before pythonfmu
 *     starts: libpython with RTLD_GLOBAL, so that extension modules (math,
 *     numpy) find its symbols, and an interpreter configured from that
 *     environment's executable, so that PATH does not decide which Python runs.
 *   - Status. pythonfmu returns fmi2OK, fmi2Discard (doStep returned False) or
 *     fmi2Fatal (a Python exception). A model that meets a user mistake logs it
 *     with status fmi2Error; the shim notices that message in its logger and
 *     makes the call return fmi2Error, as the FMI standard wants for invalid
 *     arguments. The message reaches the importer's logger unchanged.
 *   - Logging. Warnings and errors are always forwarded; fmi2OK-level messages
 *     only when the importer asked for logging (loggingOn / fmi2SetDebugLogging).
 *   - Unloading. pythonfmu 0.7.0 corrupts the heap at exit() if its library is
 *     still loaded then (see unload_inner); the shim finalises and unloads it
 *     first.
 *
 * Built by abs_cosim.build with gcc against the FMI 2.0 headers FMPy ships.
 */

#include "shim.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* --------------------------------------------------------------- instance */

typedef struct {
    fmi2Component inner;          /* pythonfmu's component */
    PoolSlot *slot;               /* where it lives (pool.c): kept for the next instance when freed */
    fmi2CallbackFunctions host;   /* the importer's callbacks */
    fmi2CallbackFunctions mine;   /* unused: pythonfmu gets the slot's callbacks (pool.c) */
    fmi2Boolean logging_on;
    int error_logged;             /* set by the logger during a call */
} Shim;

static void shim_logger(fmi2ComponentEnvironment env, fmi2String instance_name, fmi2Status status,
                        fmi2String category, fmi2String message, ...)
{
    Shim *s = (Shim *)env;
    va_list args, copy;
    char small[1024];
    char *text = small;
    int needed;

    if (status == fmi2Error || status == fmi2Fatal)
        s->error_logged = 1;
    if (s->host.logger == NULL || (status == fmi2OK && !s->logging_on))
        return;

    va_start(args, message);
    va_copy(copy, args);
    needed = vsnprintf(small, sizeof(small), message ? message : "", args);
    if (needed >= (int)sizeof(small) && (text = malloc((size_t)needed + 1)) != NULL)
        vsnprintf(text, (size_t)needed + 1, message, copy);
    else if (text == NULL)
        text = small;
    va_end(copy);
    va_end(args);

    s->host.logger(s->host.componentEnvironment, instance_name, status, category, "%s", text);
    if (text != small)
        free(text);
}

/* A call that logged an error returns at least fmi2Error. */
static fmi2Status settle(Shim *s, fmi2Status status)
{
    return (s->error_logged && status < fmi2Error) ? fmi2Error : status;
}

#define SHIM(c) Shim *s = (Shim *)(c); if (s == NULL) return fmi2Error; s->error_logged = 0
#define FORWARD(call) return settle(s, inner.call)

/* pythonfmu's component for s: made here and given back in release_inner, the two places that own
 * pythonfmu's lifetime. pythonfmu always logs to us; we decide what reaches the importer. */
static fmi2Component create_inner(Shim *s, fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                                  fmi2String fmuResourceLocation, fmi2Boolean visible)
{
    s->slot = pool_take(s, &s->host, shim_logger, instanceName, fmuType, fmuGUID, fmuResourceLocation, visible);
    return pool_inner(s->slot);
}

static void release_inner(Shim *s)
{
    pool_give_back(s->slot);
    s->slot = NULL;
    s->inner = NULL;
}

/* ------------------------------------------------------------ FMI 2.0 API */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn)
{
    char why[4200];
    Shim *s;

    if (functions == NULL)
        return NULL;
    if (!load_inner(why, sizeof(why))) {
        if (functions->logger)
            functions->logger(functions->componentEnvironment, instanceName, fmi2Error, "logStatusError",
                              "%s", why);
        return NULL;
    }
    s = (Shim *)calloc(1, sizeof(Shim));
    if (s == NULL)
        return NULL;
    s->host = *functions;
    s->mine = *functions;
    s->mine.logger = shim_logger;
    s->mine.componentEnvironment = s;
    s->logging_on = loggingOn;
    s->inner = create_inner(s, instanceName, fmuType, fmuGUID, fmuResourceLocation, visible);
    if (s->inner == NULL || s->error_logged) {
        if (s->inner != NULL)
            release_inner(s);
        free(s);
        return NULL;
    }
    return s;
}

void fmi2FreeInstance(fmi2Component c)
{
    Shim *s = (Shim *)c;
    if (s == NULL)
        return;
    release_inner(s);
    free(s);
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[])
{
    SHIM(c);
    s->logging_on = loggingOn;
    FORWARD(SetDebugLogging(s->inner, fmi2True, nCategories, categories));
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    SHIM(c);
    FORWARD(SetupExperiment(s->inner, toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime));
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) { SHIM(c); FORWARD(EnterInitializationMode(s->inner)); }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { SHIM(c); FORWARD(ExitInitializationMode(s->inner)); }
fmi2Status fmi2Terminate(fmi2Component c) { SHIM(c); FORWARD(Terminate(s->inner)); }
fmi2Status fmi2Reset(fmi2Component c) { SHIM(c); FORWARD(Reset(s->inner)); }

#define GETTER_SETTER(kind, ctype, constness)                                                     \
    fmi2Status fmi2Get##kind(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,          \
                             ctype value[])                                                       \
    {                                                                                             \
        SHIM(c);                                                                                  \
        FORWARD(Get##kind(s->inner, vr, nvr, value));                                             \
    }                                                                                             \
    fmi2Status fmi2Set##kind(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,          \
                             constness ctype value[])                                             \
    {                                                                                             \
        SHIM(c);                                                                                  \
        FORWARD(Set##kind(s->inner, vr, nvr, value));                                             \
    }

GETTER_SETTER(Real, fmi2Real, const)
GETTER_SETTER(Integer, fmi2Integer, const)
GETTER_SETTER(Boolean, fmi2Boolean, const)
GETTER_SETTER(String, fmi2String, const)

/* FMU states go through fmu_states.c (handles, envelope); what it refuses is logged here as fmi2Error. */
static fmi2Status state_result(Shim *s, fmi2Status status, const char *why)
{
    if (why[0] != '\0') {
        s->error_logged = 1;
        if (s->host.logger != NULL)
            s->host.logger(s->host.componentEnvironment, pool_instance_name(s->slot), fmi2Error, "logStatusError", "%s", why);
    }
    return settle(s, status);
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    MachineFields now = {0, 0.0, 0.0}; /* the state machine's fields go here */
    char why[512] = "";
    SHIM(c);
    return state_result(s, fmu_state_get(s->inner, s, &now, state, why, sizeof(why)), why);
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state)
{
    MachineFields restored; /* the state machine takes these when the call settles to fmi2OK */
    char why[512] = "";
    SHIM(c);
    return state_result(s, fmu_state_set(s->inner, state, &restored, why, sizeof(why)), why);
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    char why[512] = "";
    SHIM(c);
    return state_result(s, fmu_state_free(s->inner, state, why, sizeof(why)), why);
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size)
{
    char why[512] = "";
    SHIM(c);
    return state_result(s, fmu_state_serialized_size(s->inner, state, size, why, sizeof(why)), why);
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t size)
{
    char why[512] = "";
    SHIM(c);
    return state_result(s, fmu_state_serialize(s->inner, state, bytes, size, why, sizeof(why)), why);
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate *state)
{
    char why[512] = "";
    SHIM(c);
    return state_result(s, fmu_state_deserialize(s->inner, s, bytes, size, state, why, sizeof(why)), why);
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[])
{
    SHIM(c);
    FORWARD(GetDirectionalDerivative(s->inner, vUnknown_ref, nUnknown, vKnown_ref, nKnown, dvKnown, dvUnknown));
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    SHIM(c);
    FORWARD(SetRealInputDerivatives(s->inner, vr, nvr, order, value));
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    SHIM(c);
    FORWARD(GetRealOutputDerivatives(s->inner, vr, nvr, order, value));
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    SHIM(c);
    FORWARD(DoStep(s->inner, currentCommunicationPoint, communicationStepSize, noSetFMUStatePriorToCurrentPoint));
}

fmi2Status fmi2CancelStep(fmi2Component c) { SHIM(c); FORWARD(CancelStep(s->inner)); }

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Status *value)
{
    SHIM(c);
    FORWARD(GetStatus(s->inner, kind, value));
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Real *value)
{
    SHIM(c);
    FORWARD(GetRealStatus(s->inner, kind, value));
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Integer *value)
{
    SHIM(c);
    FORWARD(GetIntegerStatus(s->inner, kind, value));
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Boolean *value)
{
    SHIM(c);
    FORWARD(GetBooleanStatus(s->inner, kind, value));
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind kind, fmi2String *value)
{
    SHIM(c);
    FORWARD(GetStringStatus(s->inner, kind, value));
}
