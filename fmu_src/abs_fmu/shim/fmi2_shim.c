/*
 * fmi2_shim.c - the FMI 2.0 binary of every abs-cosim FMU.
 *
 * pythonfmu's FMI library runs the Python slave. It ships in the FMU as
 * binaries/<platform>/<model>-pythonfmu.so; this shim is <model>.so, the
 * library importers load. It forwards the FMI 2.0 calls and adds what
 * pythonfmu cannot express:
 *
 *   - Python. pythonfmu's library is not linked to libpython: it works only in
 *     a process that already runs Python (FMPy, libcosimpy). In any other host
 *     the shim loads the Python environment the FMU was built with (see
 *     python_loader.c) before pythonfmu starts.
 *   - Checks before pythonfmu. Any Python exception inside pythonfmu 0.7.0
 *     destroys the instance and leaves dangling pointers (a crash follows), and
 *     its fmi2Instantiate misreads most resource URIs. So the shim refuses, with
 *     fmi2Error and a message naming the call, what it can decide from the call
 *     alone: a component pointer that is not a live instance, a call the FMI
 *     2.0 co-simulation state machine does not allow in the instance's state
 *     (the masks of Reference-FMUs), NULL arguments, unknown value references,
 *     the wrong type, a set of an output or of a fixed parameter after
 *     initialisation, strings that are not UTF-8, the wrong GUID or fmuType, a
 *     resource location that is not this FMU's folder (resource_uri.c).
 *     Checks of values and times are the Python slave's (one source of truth).
 *   - Error policy (ours, not Reference-FMUs', which terminates the instance on
 *     any error): a refused call, and a setter or doStep the model refused with
 *     fmi2Error, change nothing, and the instance stays in its state: the host
 *     can carry on. Only fmi2Fatal from pythonfmu ends it (then only
 *     fmi2FreeInstance is allowed).
 *   - Status. pythonfmu returns fmi2OK, fmi2Discard (doStep returned False) or
 *     fmi2Fatal (a Python exception). A model that meets a user mistake logs it
 *     with status fmi2Error; the shim notices that message in its logger and
 *     makes the call return fmi2Error, as the FMI standard wants for invalid
 *     arguments. The message reaches the importer's logger as literal text.
 *   - Logging. pythonfmu always logs everything to the shim (so an error is
 *     never filtered before the shim sees it); the shim filters by the
 *     importer's categories (fmi2SetDebugLogging). Warnings and errors are
 *     forwarded unless the importer named categories that exclude them.
 *
 * Built by abs_cosim.build with gcc against the FMI 2.0 headers FMPy ships.
 */

#include "shim.h"

#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* ---------------------------------------------------------- state machine */

/* The co-simulation states of FMI 2.0 (bit flags, as Reference-FMUs' model.h), and Fatal. */
enum {
    Instantiated = 1 << 0,
    InitializationMode = 1 << 1,
    StepComplete = 1 << 2,
    StepInProgress = 1 << 3, /* never: fmi2DoStep is synchronous */
    StepFailed = 1 << 4,
    StepCanceled = 1 << 5,   /* never: see StepInProgress */
    Terminated = 1 << 6,
    Fatal = 1 << 7           /* pythonfmu returned fmi2Fatal: its instance is gone */
};

static const char *state_name(int state)
{
    switch (state) {
    case Instantiated: return "Instantiated";
    case InitializationMode: return "InitializationMode";
    case StepComplete: return "StepComplete";
    case StepInProgress: return "StepInProgress";
    case StepFailed: return "StepFailed";
    case StepCanceled: return "StepCanceled";
    case Terminated: return "Terminated";
    case Fatal: return "Fatal (after an fmi2Fatal error only fmi2FreeInstance is allowed)";
    default: return "?";
    }
}

/* Where each call is allowed: Reference-FMUs' fmi2Functions.c masks, co-simulation subset. */
#define LIVE (Instantiated | InitializationMode | StepComplete | StepFailed | StepCanceled | Terminated)
#define MASK_SetDebugLogging (LIVE | StepInProgress)
#define MASK_SetupExperiment Instantiated
#define MASK_EnterInitializationMode Instantiated
#define MASK_ExitInitializationMode InitializationMode
#define MASK_Terminate (StepComplete | StepFailed)
#define MASK_Reset LIVE
#define MASK_Get (InitializationMode | StepComplete | StepFailed | StepCanceled | Terminated)
#define MASK_Set (Instantiated | InitializationMode | StepComplete)
#define MASK_FMUstate LIVE
#define MASK_DirectionalDerivative (InitializationMode | StepComplete | StepFailed | StepCanceled | Terminated)
#define MASK_SetRealInputDerivatives (Instantiated | InitializationMode | StepComplete)
#define MASK_GetRealOutputDerivatives (StepComplete | StepFailed | StepCanceled | Terminated)
#define MASK_DoStep StepComplete
#define MASK_Status (StepComplete | StepInProgress | StepFailed | Terminated)

/* --------------------------------------------------------------- instance */

/* Categories of the modelDescription's LogCategories (pythonfmu's): what fmi2SetDebugLogging names. */
static const char *const CATEGORIES[] = {"logStatusWarning", "logStatusDiscard", "logStatusError",
                                         "logStatusFatal", "logAll"};
#define N_CATEGORIES (sizeof(CATEGORIES) / sizeof(CATEGORIES[0]))
#define LOG_ALL (1u << 4)
#define LOG_WARNINGS_AND_ERRORS 0x0fu /* Warning, Discard, Error, Fatal */

typedef struct {
    fmi2Component inner;          /* pythonfmu's component */
    PoolSlot *slot;               /* where it lives (pool.c): kept for the next instance when freed */
    fmi2CallbackFunctions host;   /* the importer's callbacks */
    char *instance_name;          /* the importer's (pythonfmu gets a fixed ASCII one) */
    char *link_folder;            /* a private folder whose "resources" links to the real one, or NULL */
    unsigned log_mask;            /* bit i: CATEGORIES[i] reaches the importer */
    int error_logged;             /* set by the logger during a call */
    int state;                    /* one of the states above */
    double time;                  /* the last communication point reached (fmi2LastSuccessfulTime) */
} Shim;

/* ---------------------------------------------------- registry of live instances */

/* Every Shim fmi2Instantiate returned and fmi2FreeInstance has not freed: a call with any other
 * pointer (freed, another FMU's, garbage) is refused without being dereferenced. */
static pthread_mutex_t registry_lock = PTHREAD_MUTEX_INITIALIZER;
static Shim **registry = NULL;
static size_t registry_count = 0, registry_size = 0;

static int registry_add(Shim *s)
{
    int ok = 1;

    pthread_mutex_lock(&registry_lock);
    if (registry_count == registry_size) {
        size_t size = registry_size ? 2 * registry_size : 16;
        Shim **grown = (Shim **)realloc(registry, size * sizeof(Shim *));
        if (grown == NULL)
            ok = 0;
        else
            registry = grown, registry_size = size;
    }
    if (ok)
        registry[registry_count++] = s;
    pthread_mutex_unlock(&registry_lock);
    return ok;
}

/* 1 if c is live; with remove, it is no longer (fmi2FreeInstance). */
static int registry_find(fmi2Component c, int remove)
{
    size_t i;
    int found = 0;

    if (c == NULL)
        return 0;
    pthread_mutex_lock(&registry_lock);
    for (i = 0; i < registry_count; i++) {
        if (registry[i] == (Shim *)c) {
            found = 1;
            if (remove)
                registry[i] = registry[--registry_count];
            break;
        }
    }
    pthread_mutex_unlock(&registry_lock);
    return found;
}

/* ---------------------------------------------------------------- logging */

static unsigned category_bit(const char *category, fmi2Status status)
{
    size_t i;

    if (category != NULL)
        for (i = 0; i < N_CATEGORIES; i++)
            if (strcmp(category, CATEGORIES[i]) == 0)
                return 1u << i;
    switch (status) { /* no category, or one of pythonfmu's own ("cppfmu"): by status */
    case fmi2Warning: return 1u << 0;
    case fmi2Discard: return 1u << 1;
    case fmi2Error: return 1u << 2;
    case fmi2Fatal: return 1u << 3;
    default: return LOG_ALL;
    }
}

/* Give text to the importer's logger as literal text, if its categories let it through. */
static void emit(Shim *s, fmi2Status status, const char *category, const char *text)
{
    if (status == fmi2Error || status == fmi2Fatal)
        s->error_logged = 1;
    if (s->host.logger == NULL || !(s->log_mask & (LOG_ALL | category_bit(category, status))))
        return;
    s->host.logger(s->host.componentEnvironment, s->instance_name, status, category, "%s", text ? text : "");
}

/* The Shim a message from pythonfmu is for (its componentEnvironment): the one place that knows. */
static Shim *shim_of_environment(fmi2ComponentEnvironment env)
{
    return (Shim *)env;
}

/* pythonfmu's logger. pythonfmu passes its message as the format and no arguments
 * (fmi2.cpp:26-30): the message is literal text and is never given to printf as a format. */
static void shim_logger(fmi2ComponentEnvironment env, fmi2String instance_name, fmi2Status status,
                        fmi2String category, fmi2String message, ...)
{
    Shim *s = shim_of_environment(env);

    (void)instance_name; /* pythonfmu's is the fixed ASCII one; the importer's is s->instance_name */
    if (s != NULL)
        emit(s, status, category, message);
}

/* The shim's own messages: "fmi2X: ..." with category logStatusError (or the status's). */
static void shim_log(Shim *s, fmi2Status status, const char *format, ...)
{
    char text[2048];
    va_list args;

    va_start(args, format);
    vsnprintf(text, sizeof(text), format, args);
    va_end(args);
    emit(s, status, status == fmi2Error ? "logStatusError" : NULL, text);
}

/* Refuse the call: a message, fmi2Error, nothing changed. */
#define REFUSE(...) do { shim_log(s, fmi2Error, __VA_ARGS__); return fmi2Error; } while (0)

/* ----------------------------------------------------------- the call gate */

/* Every call on an instance starts here: a live instance, in a state that allows the call. */
#define BEGIN(c, mask, fname)                                                                    \
    Shim *s = (Shim *)(c);                                                                       \
    if (!registry_find(c, 0))                                                                    \
        return fmi2Error; /* not an instance of this FMU: nothing to log to */                   \
    s->error_logged = 0;                                                                         \
    if (!(s->state & (mask)))                                                                    \
        REFUSE("%s is not allowed in state %s", fname, state_name(s->state))

#define NOT_NULL(p, fname)                                                                       \
    if ((p) == NULL)                                                                             \
        REFUSE("%s: argument %s must not be NULL", fname, #p)

/* What pythonfmu returned, made at least fmi2Error if a message said so; fmi2Fatal ends the instance. */
static fmi2Status settle(Shim *s, fmi2Status status)
{
    if (status == fmi2Fatal)
        s->state = Fatal;
    return (s->error_logged && status < fmi2Error) ? fmi2Error : status;
}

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

/* ------------------------------------------------------------- instances */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

static void instantiate_failed(const fmi2CallbackFunctions *functions, const char *name, const char *format, ...)
{
    char text[4400];
    va_list args;

    va_start(args, format);
    vsnprintf(text, sizeof(text), format, args);
    va_end(args);
    functions->logger(functions->componentEnvironment, name, fmi2Error, "logStatusError", "%s", text);
}

static void free_shim(Shim *s)
{
    if (s->link_folder != NULL) {
        char link[4200];
        snprintf(link, sizeof(link), "%s/resources", s->link_folder);
        unlink(link);
        rmdir(s->link_folder);
        free(s->link_folder);
    }
    free(s->instance_name);
    free(s);
}

/* pythonfmu gets a path it reads as it is (no scheme, no "%20", no "file://", UTF-8); any other
 * path is reached through a private symbolic link <tmp>/abs-fmu-XXXXXX/resources, removed with
 * the instance, and so is pythonfmu's component (pool_never_reuse): the pool keys on the path. */
static int pythonfmu_path(Shim *s, const char *folder, char *out, size_t out_size, char *why, size_t why_size)
{
    const char *tmp = getenv("TMPDIR");
    char pattern[1100];

    if (!misread_by_pythonfmu(folder)) {
        snprintf(out, out_size, "%s", folder);
        return 1;
    }
    snprintf(pattern, sizeof(pattern), "%s/abs-fmu-XXXXXX", 
             tmp && tmp[0] == '/' && strlen(tmp) < 1000 && !misread_by_pythonfmu(tmp) ? tmp : "/tmp");
    if (mkdtemp(pattern) == NULL || (s->link_folder = strdup(pattern)) == NULL) {
        snprintf(why, why_size, "cannot make a folder for a link to the resources folder \"%.1000s\"", folder);
        return 0;
    }
    snprintf(out, out_size, "%s/resources", pattern);
    if (symlink(folder, out) != 0) {
        snprintf(why, why_size, "cannot link %.1100s to the resources folder \"%.1000s\"", out, folder);
        return 0;
    }
    return 1;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn)
{
    char why[4400], folder[4096], path[4200];
    Shim *s;

    if (functions == NULL || functions->logger == NULL)
        return NULL; /* nobody to tell why (Reference-FMUs: the same) */
    if (instanceName == NULL || instanceName[0] == '\0') {
        instantiate_failed(functions, "?", "fmi2Instantiate: missing instance name (NULL or empty)");
        return NULL;
    }
    if (fmuGUID == NULL) {
        instantiate_failed(functions, instanceName, "fmi2Instantiate: wrong GUID NULL: this FMU (%s) is %s",
                           MODEL_IDENTIFIER, MODEL_GUID);
        return NULL;
    }
    if (fmuType != fmi2CoSimulation) {
        instantiate_failed(functions, instanceName, "fmi2Instantiate: fmuType %s is not supported: this FMU "
                           "is co-simulation only (fmi2CoSimulation)",
                           fmuType == fmi2ModelExchange ? "fmi2ModelExchange" : "(not an fmi2Type)");
        return NULL;
    }
    if (fmuResourceLocation == NULL) {
        instantiate_failed(functions, instanceName, "fmi2Instantiate: argument fmuResourceLocation must not "
                           "be NULL: it is the URI of the FMU's unpacked resources folder");
        return NULL;
    }
    if (!resource_folder(fmuResourceLocation, folder, sizeof(folder), why, sizeof(why))) {
        instantiate_failed(functions, instanceName, "fmi2Instantiate: %s", why);
        return NULL;
    }
    if (strcmp(fmuGUID, MODEL_GUID) != 0 && !is_a_copy_with_guid(folder, fmuGUID)) {
        instantiate_failed(functions, instanceName, "fmi2Instantiate: wrong GUID \"%.100s\": this FMU (%s) is %s",
                           fmuGUID, MODEL_IDENTIFIER, MODEL_GUID);
        return NULL;
    }
    if (!load_inner(why, sizeof(why))) {
        instantiate_failed(functions, instanceName, "%s", why);
        return NULL;
    }
    if ((s = (Shim *)calloc(1, sizeof(Shim))) == NULL || (s->instance_name = strdup(instanceName)) == NULL) {
        free(s);
        instantiate_failed(functions, instanceName, "fmi2Instantiate: out of memory");
        return NULL;
    }
    s->host = *functions;
    s->log_mask = LOG_WARNINGS_AND_ERRORS | (loggingOn ? LOG_ALL : 0);
    if (!pythonfmu_path(s, folder, path, sizeof(path), why, sizeof(why))) {
        instantiate_failed(functions, instanceName, "fmi2Instantiate: %s", why);
        free_shim(s);
        return NULL;
    }
    if (python_note()[0] != '\0') /* before pythonfmu imports the model: a missing module follows it */
        emit(s, fmi2Warning, "logStatusWarning", python_note());
    /* pythonfmu makes a Python str of the name (it must be UTF-8) and never needs the importer's */
    s->inner = create_inner(s, MODEL_IDENTIFIER, fmi2CoSimulation, MODEL_GUID, path, visible);
    if (s->link_folder != NULL) /* the link goes with this instance: its component cannot serve another */
        pool_never_reuse(s->slot);
    if (s->inner == NULL || s->error_logged || !registry_add(s)) {
        if (s->inner != NULL)
            release_inner(s);
        free_shim(s);
        return NULL;
    }
    s->state = Instantiated;
    s->time = 0.0;
    return s;
}

void fmi2FreeInstance(fmi2Component c)
{
    Shim *s = (Shim *)c;

    if (!registry_find(c, 1))
        return; /* NULL, freed already, or not ours */
    /* after fmi2Fatal pythonfmu's instance holds freed Python objects, which its destructor would
     * release again (a crash): it is left alone, a small leak instead */
    if (s->state != Fatal)
        release_inner(s);
    free_shim(s);
}

/* ---------------------------------------------------------------- logging */

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[])
{
    unsigned named = 0;
    size_t i, k;

    BEGIN(c, MASK_SetDebugLogging, "fmi2SetDebugLogging");
    if (nCategories > 0 && categories == NULL)
        REFUSE("fmi2SetDebugLogging: argument categories must not be NULL (nCategories = %zu)", nCategories);
    for (i = 0; i < nCategories; i++) {
        if (categories[i] == NULL)
            REFUSE("fmi2SetDebugLogging: categories[%zu] must not be NULL", i);
        for (k = 0; k < N_CATEGORIES && strcmp(categories[i], CATEGORIES[k]) != 0; k++)
            ;
        if (k == N_CATEGORIES)
            REFUSE("fmi2SetDebugLogging: categories[%zu] = \"%.200s\" is not a log category of this FMU: "
                   "allowed logStatusWarning, logStatusDiscard, logStatusError, logStatusFatal, logAll", i,
                   categories[i]);
        named |= 1u << k;
    }
    if (nCategories == 0) /* all messages, or none but warnings and errors: a failing call always says why */
        s->log_mask = LOG_WARNINGS_AND_ERRORS | (loggingOn ? LOG_ALL : 0);
    else if (loggingOn) /* only these */
        s->log_mask = (named & LOG_ALL) ? (LOG_ALL | LOG_WARNINGS_AND_ERRORS) : named;
    else                /* these no more */
        s->log_mask = (named & LOG_ALL) ? 0 : s->log_mask & ~named;
    /* pythonfmu's filter would drop the error messages the shim's status depends on: it logs all */
    FORWARD(SetDebugLogging(s->inner, fmi2True, 0, NULL));
}

/* ------------------------------------------------------------- life cycle */

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    fmi2Status status;

    BEGIN(c, MASK_SetupExperiment, "fmi2SetupExperiment");
    /* the values are the slave's to check (finite, ordered): one source of truth */
    status = settle(s, inner.SetupExperiment(s->inner, toleranceDefined, tolerance, startTime, stopTimeDefined,
                                             stopTime));
    if (status <= fmi2Warning)
        s->time = startTime;
    return status;
}

/* A transition taken when the model accepted the call; otherwise the state stays (our error policy). */
static fmi2Status transition(Shim *s, fmi2Status status, int next)
{
    status = settle(s, status);
    if (status <= fmi2Warning)
        s->state = next;
    return status;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    BEGIN(c, MASK_EnterInitializationMode, "fmi2EnterInitializationMode");
    return transition(s, inner.EnterInitializationMode(s->inner), InitializationMode);
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    BEGIN(c, MASK_ExitInitializationMode, "fmi2ExitInitializationMode");
    /* refused (a parameter the model cannot take): still InitializationMode, where it can be fixed */
    return transition(s, inner.ExitInitializationMode(s->inner), StepComplete);
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    BEGIN(c, MASK_Terminate, "fmi2Terminate");
    return transition(s, inner.Terminate(s->inner), Terminated);
}

fmi2Status fmi2Reset(fmi2Component c)
{
    fmi2Status status;

    BEGIN(c, MASK_Reset, "fmi2Reset");
    status = transition(s, inner.Reset(s->inner), Instantiated);
    if (s->state == Instantiated)
        s->time = 0.0;
    return status;
}

/* --------------------------------------------------- getters and setters */

/* More value references than any sane call: an nvr beyond it is a garbage size, not a request. */
#define MAX_NVR (16 * (model_variable_count + 1))
/* A String value longer than this is refused (our String variables are names: presets, tables). */
#define MAX_STRING_BYTES ((size_t)1 << 20)

static int accessed_by(VariableType variable, VariableType function)
{
    return variable == function || (variable == TYPE_Enumeration && function == TYPE_Integer);
}

/* Check every value reference of a get or set call before any is forwarded, so that a refused call
 * has had no effect at all. set: the values must be settable now (an input; a parameter, fixed ones
 * only before initialisation ends). */
static int check_references(Shim *s, const char *fname, VariableType type, int set,
                            const fmi2ValueReference vr[], size_t nvr)
{
    size_t i;

    if (nvr > MAX_NVR) {
        shim_log(s, fmi2Error, "%s: nvr = %zu is not a number of value references (this FMU has %zu "
                 "variables)", fname, nvr, model_variable_count);
        return 0;
    }
    for (i = 0; i < nvr; i++) {
        const ModelVariable *v = model_variable(vr[i]);
        if (v == NULL) {
            shim_log(s, fmi2Error, "%s: unknown value reference %u (vr[%zu]): this FMU's are in its "
                     "modelDescription.xml", fname, vr[i], i);
            return 0;
        }
        if (!accessed_by(v->type, type)) {
            shim_log(s, fmi2Error, "%s: value reference %u (%s) is a%s %s, not a%s %s", fname, vr[i], v->name,
                     v->type == TYPE_Integer || v->type == TYPE_Enumeration ? "n" : "", type_name(v->type),
                     type == TYPE_Integer ? "n" : "", type_name(type));
            return 0;
        }
        if (!set)
            continue;
        if (v->causality != CAUSALITY_input && v->causality != CAUSALITY_parameter) {
            shim_log(s, fmi2Error, "%s: value reference %u (%s) is %s and cannot be set", fname, vr[i], v->name,
                     causality_name(v->causality));
            return 0;
        }
        if (v->variability == VARIABILITY_constant) {
            shim_log(s, fmi2Error, "%s: value reference %u (%s) is a constant and cannot be set", fname, vr[i],
                     v->name);
            return 0;
        }
        if (v->causality == CAUSALITY_parameter && v->variability == VARIABILITY_fixed &&
            !(s->state & (Instantiated | InitializationMode))) {
            shim_log(s, fmi2Error, "%s: value reference %u (%s) is a fixed parameter: it can only be set "
                     "before fmi2ExitInitializationMode (state %s)", fname, vr[i], v->name,
                     state_name(s->state));
            return 0;
        }
    }
    return 1;
}

#define GETTER(kind, ctype)                                                                        \
    fmi2Status fmi2Get##kind(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,          \
                             ctype value[])                                                       \
    {                                                                                             \
        BEGIN(c, MASK_Get, "fmi2Get" #kind);                                                      \
        if (nvr == 0)                                                                             \
            return fmi2OK;                                                                        \
        NOT_NULL(vr, "fmi2Get" #kind);                                                            \
        NOT_NULL(value, "fmi2Get" #kind);                                                         \
        if (!check_references(s, "fmi2Get" #kind, TYPE_##kind, 0, vr, nvr))                       \
            return fmi2Error;                                                                     \
        FORWARD(Get##kind(s->inner, vr, nvr, value));                                             \
    }

GETTER(Real, fmi2Real)
GETTER(Integer, fmi2Integer)
GETTER(Boolean, fmi2Boolean)
GETTER(String, fmi2String)

#define SETTER_BEGIN(kind, ctype)                                                                  \
    fmi2Status fmi2Set##kind(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,          \
                             const ctype value[])                                                 \
    {                                                                                             \
        BEGIN(c, MASK_Set, "fmi2Set" #kind);                                                      \
        if (nvr == 0)                                                                             \
            return fmi2OK;                                                                        \
        NOT_NULL(vr, "fmi2Set" #kind);                                                            \
        NOT_NULL(value, "fmi2Set" #kind);                                                         \
        if (!check_references(s, "fmi2Set" #kind, TYPE_##kind, 1, vr, nvr))                       \
            return fmi2Error;

SETTER_BEGIN(Real, fmi2Real)
    FORWARD(SetReal(s->inner, vr, nvr, value));
}

SETTER_BEGIN(Integer, fmi2Integer)
    FORWARD(SetInteger(s->inner, vr, nvr, value));
}

SETTER_BEGIN(Boolean, fmi2Boolean)
    fmi2Boolean small[64], *normal = nvr <= 64 ? small : (fmi2Boolean *)malloc(nvr * sizeof(fmi2Boolean));
    fmi2Status status;
    size_t i;

    if (normal == NULL)
        REFUSE("fmi2SetBoolean: out of memory");
    for (i = 0; i < nvr; i++) /* any nonzero is true (C): pythonfmu gets 0 or 1 */
        normal[i] = value[i] ? fmi2True : fmi2False;
    status = settle(s, inner.SetBoolean(s->inner, vr, nvr, normal));
    if (normal != small)
        free(normal);
    return status;
}

SETTER_BEGIN(String, fmi2String)
    size_t i, bad_at;

    for (i = 0; i < nvr; i++) {
        const ModelVariable *v = model_variable(vr[i]);
        if (value[i] == NULL)
            REFUSE("fmi2SetString: value[%zu] for value reference %u (%s) must not be NULL", i, vr[i], v->name);
        if (strnlen(value[i], MAX_STRING_BYTES + 1) > MAX_STRING_BYTES)
            REFUSE("fmi2SetString: value[%zu] for value reference %u (%s) is longer than %zu bytes", i, vr[i],
                   v->name, MAX_STRING_BYTES);
        if (utf8_invalid(value[i], &bad_at))
            REFUSE("fmi2SetString: value[%zu] for value reference %u (%s) is not valid UTF-8 (byte 0x%02x at "
                   "offset %zu)", i, vr[i], v->name, (unsigned char)value[i][bad_at], bad_at);
    }
    FORWARD(SetString(s->inner, vr, nvr, value));
}

/* ------------------------------------------------------------ FMU states */

/* The bodies are fmu_states.c's (handles, envelope); here the gate, and what fmu_states.c refuses logged
 * as fmi2Error. */
#define FMU_STATE_GATE(c, fname) BEGIN(c, MASK_FMUstate, fname)

static fmi2Status state_result(Shim *s, fmi2Status status, const char *why)
{
    if (why[0] != '\0')
        shim_log(s, fmi2Error, "%s", why);
    return settle(s, status);
}

/* The machine state an FMU state carries: restored with it by fmi2SetFMUstate. */
static MachineFields machine_fields(const Shim *s)
{
    MachineFields now = {s->state, s->time, 0.0};
    return now;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    MachineFields now;
    char why[512] = "";

    FMU_STATE_GATE(c, "fmi2GetFMUstate");
    now = machine_fields(s);
    return state_result(s, fmu_state_get(s->inner, s, &now, state, why, sizeof(why)), why);
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state)
{
    MachineFields restored = {0, 0.0, 0.0};
    fmi2Status status;
    char why[512] = "";

    FMU_STATE_GATE(c, "fmi2SetFMUstate");
    status = state_result(s, fmu_state_set(s->inner, state, &restored, why, sizeof(why)), why);
    /* the instance is where the state was taken: its machine state and time too (a state of a live
     * state only: the envelope's CRC vouches for the bytes, this for their meaning) */
    if (status <= fmi2Warning && (restored.sm_state & LIVE) && !(restored.sm_state & (restored.sm_state - 1))) {
        s->state = restored.sm_state;
        s->time = restored.t_next;
    }
    return status;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    char why[512] = "";

    FMU_STATE_GATE(c, "fmi2FreeFMUstate");
    return state_result(s, fmu_state_free(s->inner, state, why, sizeof(why)), why);
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size)
{
    char why[512] = "";

    FMU_STATE_GATE(c, "fmi2SerializedFMUstateSize");
    return state_result(s, fmu_state_serialized_size(s->inner, state, size, why, sizeof(why)), why);
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t size)
{
    char why[512] = "";

    FMU_STATE_GATE(c, "fmi2SerializeFMUstate");
    return state_result(s, fmu_state_serialize(s->inner, state, bytes, size, why, sizeof(why)), why);
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate *state)
{
    char why[512] = "";

    FMU_STATE_GATE(c, "fmi2DeSerializeFMUstate");
    return state_result(s, fmu_state_deserialize(s->inner, s, bytes, size, state, why, sizeof(why)), why);
}

/* ---------------------------------------------------- what this FMU lacks */

/* Never forwarded: pythonfmu only logs for these (fmi2.cpp:501-543). Directional derivatives are the
 * shim's own (derivatives.c), from the slave's partials, where the FMU provides them. */

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[])
{
    char why[512] = "";

    BEGIN(c, MASK_DirectionalDerivative, "fmi2GetDirectionalDerivative");
    return state_result(s, directional_derivative(s->inner, vUnknown_ref, nUnknown, vKnown_ref, nKnown, dvKnown,
                                                  dvUnknown, why, sizeof(why)), why);
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    (void)vr, (void)nvr, (void)order, (void)value;
    BEGIN(c, MASK_SetRealInputDerivatives, "fmi2SetRealInputDerivatives");
    REFUSE("fmi2SetRealInputDerivatives is not supported: this FMU has canInterpolateInputs=\"false\"");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    (void)vr, (void)nvr, (void)order, (void)value;
    BEGIN(c, MASK_GetRealOutputDerivatives, "fmi2GetRealOutputDerivatives");
    REFUSE("fmi2GetRealOutputDerivatives is not supported: this FMU has no output derivatives "
           "(maxOutputDerivativeOrder=\"0\")");
}

fmi2Status fmi2CancelStep(fmi2Component c)
{
    /* Reference-FMUs' mask is StepInProgress, a state this FMU never is in */
    BEGIN(c, LIVE, "fmi2CancelStep");
    REFUSE("fmi2CancelStep is not allowed in state %s: fmi2DoStep is synchronous (it never returns "
           "fmi2Pending), so there is no step in progress to cancel", state_name(s->state));
}

/* ------------------------------------------------------------------ steps */

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    fmi2Status status;

    BEGIN(c, MASK_DoStep, "fmi2DoStep");
    /* t and h are the slave's to check (finite, t where the last step ended, work bounded) */
    status = settle(s, inner.DoStep(s->inner, currentCommunicationPoint, communicationStepSize,
                                    noSetFMUStatePriorToCurrentPoint));
    if (status <= fmi2Warning)
        s->time = currentCommunicationPoint + communicationStepSize;
    else if (status == fmi2Discard)
        s->state = StepFailed; /* the slave stopped without an error (FMI 2.0 section 4.2.4) */
    /* fmi2Error: the slave refused the step and changed nothing: still StepComplete */
    return status;
}

/* ------------------------------------------------------------------ status */

/* As Reference-FMUs: fmi2Pending never happens, so only fmi2LastSuccessfulTime and fmi2Terminated
 * have answers. Not forwarded: pythonfmu's fmi2Terminated is true after any refused step. */
static fmi2Status no_status(Shim *s, const char *fname, fmi2StatusKind kind)
{
    static const char *const kinds[] = {"fmi2DoStepStatus", "fmi2PendingStatus", "fmi2LastSuccessfulTime",
                                        "fmi2Terminated"};
    if ((unsigned)kind > fmi2Terminated)
        REFUSE("%s: %d is not an fmi2StatusKind", fname, (int)kind);
    shim_log(s, fmi2Discard, "%s: %s has no value here: fmi2DoStep never returns fmi2Pending", fname,
             kinds[kind]);
    return fmi2Discard;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Status *value)
{
    BEGIN(c, MASK_Status, "fmi2GetStatus");
    NOT_NULL(value, "fmi2GetStatus");
    return no_status(s, "fmi2GetStatus", kind);
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Real *value)
{
    BEGIN(c, MASK_Status, "fmi2GetRealStatus");
    NOT_NULL(value, "fmi2GetRealStatus");
    if (kind != fmi2LastSuccessfulTime)
        return no_status(s, "fmi2GetRealStatus", kind);
    *value = s->time;
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Integer *value)
{
    BEGIN(c, MASK_Status, "fmi2GetIntegerStatus");
    NOT_NULL(value, "fmi2GetIntegerStatus");
    return no_status(s, "fmi2GetIntegerStatus", kind);
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Boolean *value)
{
    BEGIN(c, MASK_Status, "fmi2GetBooleanStatus");
    NOT_NULL(value, "fmi2GetBooleanStatus");
    if (kind != fmi2Terminated)
        return no_status(s, "fmi2GetBooleanStatus", kind);
    *value = fmi2False; /* the models never ask the master to end the simulation */
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind kind, fmi2String *value)
{
    BEGIN(c, MASK_Status, "fmi2GetStringStatus");
    NOT_NULL(value, "fmi2GetStringStatus");
    return no_status(s, "fmi2GetStringStatus", kind);
}
