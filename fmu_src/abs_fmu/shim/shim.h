/*
 * shim.h - what the parts of the FMU binary share (see fmi2_shim.c for what the shim is).
 *
 *   python_loader.c  loads Python (when the host runs none) and pythonfmu's library: `inner`
 *   fmi2_shim.c      the FMI 2.0 functions importers call
 *   fmu_states.c     FMU-state handles and the serialization envelope around pythonfmu's states
 *   pool.c           pythonfmu's components, reused from one instance to the next
 */
#ifndef ABS_SHIM_H
#define ABS_SHIM_H

#define _GNU_SOURCE
#include <stddef.h>

#include "fmi2Functions.h"

/* Which FMU this binary is: the builder passes both (-D), from the modelDescription it writes. */
#ifndef MODEL_IDENTIFIER
#error "compile with -DMODEL_IDENTIFIER=\"<model>\" -DMODEL_GUID=\"{...}\" (abs_cosim.build does)"
#endif

/* pythonfmu's FMI functions, resolved from <model>-pythonfmu.so by load_inner. */
#define INNER_FUNCTIONS(X)                                                    \
    X(Instantiate) X(FreeInstance) X(SetDebugLogging) X(SetupExperiment)     \
    X(EnterInitializationMode) X(ExitInitializationMode) X(Terminate)        \
    X(Reset) X(GetReal) X(GetInteger) X(GetBoolean) X(GetString)             \
    X(SetReal) X(SetInteger) X(SetBoolean) X(SetString) X(GetFMUstate)       \
    X(SetFMUstate) X(FreeFMUstate) X(SerializedFMUstateSize)                 \
    X(SerializeFMUstate) X(DeSerializeFMUstate) X(GetDirectionalDerivative)  \
    X(SetRealInputDerivatives) X(GetRealOutputDerivatives) X(DoStep)         \
    X(CancelStep) X(GetStatus) X(GetRealStatus) X(GetIntegerStatus)          \
    X(GetBooleanStatus) X(GetStringStatus)

typedef struct {
#define DECLARE(name) fmi2##name##TYPE *name;
    INNER_FUNCTIONS(DECLARE)
#undef DECLARE
} InnerFunctions;

extern InnerFunctions inner;

/* Load Python if needed and pythonfmu's library, once per process (thread-safe). On failure returns 0
 * with the reason in why. */
int load_inner(char *why, size_t why_size);

/* ------------------------------------------------------------- FMU states (fmu_states.c)
 *
 * fmi2GetFMUstate hands the host a handle of ours, never pythonfmu's PyObject*: pythonfmu casts any
 * pointer it is given to a PyObject*, so a made-up or foreign pointer would crash the host. Only handles
 * in the registry of live handles, tagged with this FMU's GUID, reach pythonfmu. Serialized states are
 * wrapped in an envelope (fmu_states.c) checked before pythonfmu sees a byte.
 *
 * Every function returns the status; when it refuses (an argument, not pythonfmu), it writes the
 * message into why (why[0] stays 0 otherwise) for the caller to log as fmi2Error. */

/* The shim's own part of an FMU state: the state machine's fields at fmi2GetFMUstate, restored by a
 * successful fmi2SetFMUstate and carried in the serialized form. fmu_states.c only stores them. */
typedef struct {
    int sm_state;
    double t_next, stop;
} MachineFields;

fmi2Status fmu_state_get(fmi2Component inner_c, const void *owner, const MachineFields *now, fmi2FMUstate *state,
                         char *why, size_t why_size);
fmi2Status fmu_state_set(fmi2Component inner_c, fmi2FMUstate state, MachineFields *restored, char *why,
                         size_t why_size);
fmi2Status fmu_state_free(fmi2Component inner_c, fmi2FMUstate *state, char *why, size_t why_size);
fmi2Status fmu_state_serialized_size(fmi2Component inner_c, fmi2FMUstate state, size_t *size, char *why,
                                     size_t why_size);
fmi2Status fmu_state_serialize(fmi2Component inner_c, fmi2FMUstate state, fmi2Byte bytes[], size_t size,
                               char *why, size_t why_size);
fmi2Status fmu_state_deserialize(fmi2Component inner_c, const void *owner, const fmi2Byte bytes[], size_t size,
                                 fmi2FMUstate *state, char *why, size_t why_size);

/* ------------------------------------------------------------ instance pool (pool.c)
 *
 * Each inner fmi2Instantiate makes pythonfmu execute the model file again and leak the class it makes
 * (about 13-22 kB), while inner fmi2Reset does not leak. So a freed instance's pythonfmu component is
 * reset and kept in a slot; the next fmi2Instantiate with the same resource location takes it. Memory
 * is then bounded by the peak number of simultaneous instances, not by the number of cycles.
 * ABS_FMU_NO_POOL=1 in the environment turns reuse off (benchmarks/fmu_memory.py compares both). */

typedef struct PoolSlot PoolSlot;

/* A slot for owner (a Shim*) until pool_give_back: a reset idle one made with the same resource location,
 * or a new one. pythonfmu's messages reach logger(owner, <instanceName>, ...); NULL on failure
 * (pythonfmu's own message went to the logger). */
PoolSlot *pool_take(void *owner, const fmi2CallbackFunctions *host, fmi2CallbackLogger logger,
                    fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID, fmi2String fmuResourceLocation,
                    fmi2Boolean visible);
fmi2Component pool_inner(const PoolSlot *slot);
/* Reset the slot's component and keep it for the next instance (or free it: reset failed, pooling off). */
void pool_give_back(PoolSlot *slot);
/* The owner's instance name (pythonfmu keeps the name of the slot's first instance). */
fmi2String pool_instance_name(const PoolSlot *slot);
/* Free every idle slot: python_loader.c's unload_inner, before pythonfmu finalises. */
void pool_drain(void);

#endif
