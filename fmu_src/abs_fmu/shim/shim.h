/*
 * shim.h - what the parts of the FMU binary share (see fmi2_shim.c for what the shim is).
 *
 *   python_loader.c  loads Python (when the host runs none) and pythonfmu's library: `inner`
 *   fmi2_shim.c      the FMI 2.0 functions importers call: the state machine, the checks, forwarding
 *   variables.c      the FMU's variables (model_table.h, generated from its modelDescription.xml)
 *   resource_uri.c   fmuResourceLocation: URI to a path pythonfmu reads correctly
 *   fmu_states.c     FMU-state handles and the serialization envelope around pythonfmu's states
 *   pool.c           pythonfmu's components, reused from one instance to the next
 *   derivatives.c    fmi2GetDirectionalDerivative from the slave's partials
 */
#ifndef ABS_SHIM_H
#define ABS_SHIM_H

#define _GNU_SOURCE
#include <stddef.h>

#include "fmi2Functions.h"

/* Which FMU this binary is: the builder passes both (-D), from the modelDescription it writes. */
#ifndef MODEL_IDENTIFIER
#error "compile with -DMODEL_IDENTIFIER=\"<model>\" -DMODEL_GUID=\"{...}\" (abs_cosim.build does)"
/* ------------------------------------------------------------ directional derivatives (derivatives.c)
 *
 * dvUnknown = (d unknowns / d knowns) dvKnown at the instance's current inputs and state, from the
 * partials the Python slave gives at hidden value references (abs_fmu/derivatives.py) for the direct
 * dependencies model_table.h lists. Refuses (fmi2Error, the reason in why) an FMU without
 * providesDirectionalDerivative, NULL arrays, absurd sizes, and value references that are not this FMU's
 * Real outputs (unknowns) and inputs (knowns); otherwise returns pythonfmu's status. The state machine is
 * fmi2_shim.c's. */
fmi2Status directional_derivative(fmi2Component inner_c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                  const fmi2ValueReference vKnown_ref[], size_t nKnown, const fmi2Real dvKnown[],
                                  fmi2Real dvUnknown[], char *why, size_t why_size);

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

/* What the loader did that the importer should know (the Python it used where the recorded environment is
 * missing), or "": fmi2Instantiate gives it to every instance's logger as a warning. */
const char *python_note(void);

/* ---------------------------------------------------------- variables.c */

/* One ScalarVariable of the modelDescription.xml the builder compiled in (model_table.h). */
typedef enum { TYPE_Real, TYPE_Integer, TYPE_Boolean, TYPE_String, TYPE_Enumeration } VariableType;
typedef enum {
    CAUSALITY_parameter, CAUSALITY_calculatedParameter, CAUSALITY_input, CAUSALITY_output,
    CAUSALITY_local, CAUSALITY_independent
} Causality;
typedef enum {
    VARIABILITY_constant, VARIABILITY_fixed, VARIABILITY_tunable, VARIABILITY_discrete,
    VARIABILITY_continuous
} Variability;
typedef struct {
    fmi2ValueReference vr;
    VariableType type;
    Causality causality;
    Variability variability;
    const char *name;
} ModelVariable;

extern const size_t model_variable_count;
/* The variable with value reference vr, or NULL. */
const ModelVariable *model_variable(fmi2ValueReference vr);
const char *type_name(VariableType type);           /* "Real" ... */
const char *causality_name(Causality causality);    /* "an output" ... */
/* 0 if text is strict UTF-8 (as Python's decoder: no overlong forms, surrogates, > U+10FFFF);
 * else 1 with the offset of the first bad byte in *bad_at. */
int utf8_invalid(const char *text, size_t *bad_at);

/* ------------------------------------------------------- resource_uri.c */

/* The folder fmuResourceLocation names, as a plain path in path[path_size]: file:///p, file:/p,
 * file://localhost/p with every %XX decoded, or a plain absolute path taken as it is. The folder
 * must hold a readable slavemodule.txt and the .py it names. On failure returns 0 with the reason
 * (naming the URI and the decoded path) in why. */
int resource_folder(const char *uri, char *path, size_t path_size, char *why, size_t why_size);
/* A copy of this FMU with other start values (harness/engines/ssp_starts.py) has the same binary and
 * a GUID of its own: its resources folder records that GUID (line 1) and this FMU's (line 2) here. */
#define COPY_GUID_FILE "guid-of-copy.txt"
/* 1 if folder is the resources folder of such a copy whose GUID is guid. */
int is_a_copy_with_guid(const char *folder, const char *guid);
/* 1 if pythonfmu 0.7.0 would read path wrongly as its resource location: it decodes "%20", drops
 * the first "file://" anywhere in it, and needs UTF-8. */
int misread_by_pythonfmu(const char *path);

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
/* The slot is not kept when given back: its resource location is one of a kind (fmi2_shim.c's private
 * link to a folder pythonfmu would misread, removed with the instance). */
void pool_never_reuse(PoolSlot *slot);
/* Free every idle slot: python_loader.c's unload_inner, before pythonfmu finalises. */
void pool_drain(void);

/* ------------------------------------------------------------ directional derivatives (derivatives.c)
 *
 * dvUnknown = (d unknowns / d knowns) dvKnown at the instance's current inputs and state, from the
 * partials the Python slave gives at hidden value references (abs_fmu/derivatives.py) for the direct
 * dependencies model_table.h lists. Refuses (fmi2Error, the reason in why) an FMU without
 * providesDirectionalDerivative, NULL arrays, absurd sizes, and value references that are not this FMU's
 * Real outputs (unknowns) and inputs (knowns); otherwise returns pythonfmu's status. The state machine is
 * fmi2_shim.c's. */
fmi2Status directional_derivative(fmi2Component inner_c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                  const fmi2ValueReference vKnown_ref[], size_t nKnown, const fmi2Real dvKnown[],
                                  fmi2Real dvUnknown[], char *why, size_t why_size);

#endif
