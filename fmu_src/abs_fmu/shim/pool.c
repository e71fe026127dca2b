/*
 * pool.c - pythonfmu's components, reused from one instance to the next (see shim.h).
 *
 * pythonfmu 0.7.0's fmi2Instantiate executes the model file again (findClass) and leaks the class it
 * makes, its MRO list and a sys.path entry: 13-22 kB per call, for ever. Its fmi2Reset only builds a
 * new Python instance from the class it already has, and leaks nothing. So fmi2FreeInstance resets the
 * component and keeps it here, idle; the next fmi2Instantiate with the same resource location takes it
 * instead of making a new one.
 *
 * What pythonfmu keeps from its instantiation, and how a reused component stays like a fresh one:
 *   - the callbacks pointer: each slot owns its fmi2CallbackFunctions, whose logger is pool_logger with
 *     the slot as environment; pool_logger passes a message on to the slot's current owner and drops
 *     it while the slot is idle;
 *   - the instance name (in its logger and in the Python instance): pool_logger replaces it by the
 *     current owner's; our slave never reads it;
 *   - the debug-logging categories: cleared when the slot is given back;
 *   - the Python instance: fmi2Reset replaces it by one made from the same class with the same
 *     arguments, so no parameter, input or state of a previous life survives.
 * A slot that logged an error when it was made or reset is freed, not kept.
 */
#include "shim.h"

#include <dlfcn.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

struct PoolSlot {
    fmi2Component inner;              /* pythonfmu's component */
    fmi2CallbackFunctions callbacks;  /* what pythonfmu keeps a pointer to: lives as long as the slot */
    fmi2CallbackLogger logger;        /* the owner's logger (the shim's), called with env = owner */
    void *owner;                      /* the Shim using the slot; NULL while idle */
    char *instance_name;              /* the owner's instance name */
    char *resources;                  /* the resource location it was made with: the key for reuse */
    fmi2Boolean visible;
    int error_logged;                 /* pythonfmu logged an error since adopt or since the reset began */
    int broken;                       /* its instantiation logged an error: never reused */
    PoolSlot *next;                   /* in the idle list */
};

static pthread_mutex_t pool_lock = PTHREAD_MUTEX_INITIALIZER;
static PoolSlot *idle = NULL;

static int pooling_on(void)
{
    const char *off = getenv("ABS_FMU_NO_POOL");
    return off == NULL || off[0] == '\0' || strcmp(off, "0") == 0;
}

/* pythonfmu's messages: to the owner, under the owner's name; pythonfmu never passes varargs (its
 * message is the format), so the message goes on exactly as it came. */
static void pool_logger(fmi2ComponentEnvironment env, fmi2String instance_name, fmi2Status status,
                        fmi2String category, fmi2String message, ...)
{
    PoolSlot *slot = (PoolSlot *)env;
    void *owner = slot->owner;

    (void)instance_name;
    if (status == fmi2Error || status == fmi2Fatal)
        slot->error_logged = 1;
    if (owner != NULL)
        slot->logger(owner, slot->instance_name, status, category, message);
}

static void slot_free(PoolSlot *slot)
{
    if (slot->inner != NULL)
        inner.FreeInstance(slot->inner);
    free(slot->instance_name);
    free(slot->resources);
    free(slot);
}

static void adopt(PoolSlot *slot, void *owner, const fmi2CallbackFunctions *host, fmi2CallbackLogger logger,
                  char *instance_name)
{
    free(slot->instance_name);
    slot->instance_name = instance_name;
    slot->callbacks = *host;
    slot->callbacks.logger = pool_logger;
    slot->callbacks.componentEnvironment = slot;
    slot->logger = logger;
    slot->error_logged = 0;
    slot->next = NULL;
    slot->owner = owner;
}

PoolSlot *pool_take(void *owner, const fmi2CallbackFunctions *host, fmi2CallbackLogger logger,
                    fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID, fmi2String fmuResourceLocation,
                    fmi2Boolean visible)
{
    char *name = strdup(instanceName != NULL ? instanceName : "");
    PoolSlot *slot = NULL, **link;

    if (name == NULL)
        return NULL;
    if (fmuResourceLocation != NULL && pooling_on()) {
        pthread_mutex_lock(&pool_lock);
        for (link = &idle; *link != NULL; link = &(*link)->next) {
            if ((*link)->visible == visible && strcmp((*link)->resources, fmuResourceLocation) == 0) {
                slot = *link;
                *link = slot->next;
                break;
            }
        }
        pthread_mutex_unlock(&pool_lock);
        if (slot != NULL) {
            adopt(slot, owner, host, logger, name);
            return slot;
        }
    }
    if ((slot = calloc(1, sizeof(*slot))) == NULL ||
        (fmuResourceLocation != NULL && (slot->resources = strdup(fmuResourceLocation)) == NULL)) {
        free(slot);
        free(name);
        return NULL;
    }
    adopt(slot, owner, host, logger, name);
    slot->visible = visible;
    /* loggingOn always: pythonfmu would drop messages otherwise; the shim decides what the host sees */
    slot->inner = inner.Instantiate(instanceName, fmuType, fmuGUID, fmuResourceLocation, &slot->callbacks, visible,
                                    fmi2True);
    if (slot->inner == NULL) {
        slot_free(slot);
        return NULL;
    }
    slot->broken = slot->error_logged;
    return slot;
}

void pool_never_reuse(PoolSlot *slot)
{
    if (slot != NULL)
        slot->broken = 1;
}

fmi2Component pool_inner(const PoolSlot *slot)
{
    return slot != NULL ? slot->inner : NULL;
}

void pool_give_back(PoolSlot *slot)
{
    if (slot == NULL)
        return;
    slot->owner = NULL; /* from here on its messages reach no one */
    if (slot->broken || slot->resources == NULL || !pooling_on()) {
        slot_free(slot);
        return;
    }
    slot->error_logged = 0;
    if (inner.Reset(slot->inner) != fmi2OK || slot->error_logged ||
        inner.SetDebugLogging(slot->inner, fmi2True, 0, NULL) != fmi2OK) {
        slot_free(slot);
        return;
    }
    pthread_mutex_lock(&pool_lock);
    slot->next = idle;
    idle = slot;
    pthread_mutex_unlock(&pool_lock);
}

/* At a Python host's exit, the C atexit handlers (unload_inner) run after Python was finalised: the
 * components cannot be freed then (pythonfmu would take the GIL of a dead interpreter), nor need to be. */
static int python_alive(void)
{
    int (*is_initialized)(void);
    *(void **)&is_initialized = dlsym(RTLD_DEFAULT, "Py_IsInitialized");
    return is_initialized != NULL && is_initialized();
}

void pool_drain(void)
{
    PoolSlot *slot, *next;
    int alive = python_alive();

    pthread_mutex_lock(&pool_lock);
    slot = idle;
    idle = NULL;
    pthread_mutex_unlock(&pool_lock);
    for (; slot != NULL; slot = next) {
        next = slot->next;
        if (!alive)
            slot->inner = NULL;
        slot_free(slot);
    }
}
