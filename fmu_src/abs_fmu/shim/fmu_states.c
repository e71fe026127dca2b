/*
 * fmu_states.c - FMU-state handles and the serialization envelope (see shim.h).
 *
 * pythonfmu 0.7.0 hands out its PyObject* as the fmi2FMUstate and takes back whatever pointer the host
 * gives: a made-up pointer, a state of another FMU binary or a freed one is dereferenced as a PyObject
 * (a crash); fmi2FreeFMUstate does not clear *state (a double free by the host is a double DECREF);
 * "copy into the existing state" overwrites *state and leaks the old one; fmi2SerializeFMUstate copies
 * the host's size bytes out of a bytes object of its own size (an over-read); and bytes that are not
 * a state raise inside pythonfmu, which then destroys the instance (a crash a few calls later). So the
 * host only ever sees handles of ours, and serialized states are wrapped in an envelope checked before
 * a byte reaches pythonfmu:
 *
 *   offset  size  field
 *        0     8  "ABSFMUS1"
 *        8    38  MODEL_GUID, the FMU whose state it is
 *       46     4  sm_state (u32, little-endian)       the shim's state machine (MachineFields)
 *       50     8  t_next (f64, little-endian)
 *       58     8  stop (f64, little-endian)
 *       66     8  n = length of pythonfmu's bytes (u64, little-endian)
 *       74     n  pythonfmu's serialized state
 *   74 + n     4  CRC-32 (IEEE, as zlib.crc32) of everything before it (u32, little-endian)
 *
 * The envelope is a function of the state, so serialization stays deterministic.
 */
#include "shim.h"

#include <inttypes.h>
#include <stdarg.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define STATE_MAGIC 0x41425353u /* "ABSS": a live handle of ours */
#define ENVELOPE_MAGIC "ABSFMUS1"
#define GUID_LEN 38             /* "{xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx}" */
#define HEADER_LEN (8 + GUID_LEN + 4 + 8 + 8 + 8)
#define TRAILER_LEN 4

_Static_assert(sizeof(MODEL_GUID) - 1 == GUID_LEN, "MODEL_GUID must be a braced 36-character GUID");

typedef struct {
    uint32_t magic;
    const char *guid;       /* MODEL_GUID of the binary that made it */
    const void *owner;      /* the Shim that took or deserialized it (for the record) */
    fmi2FMUstate inner;     /* pythonfmu's state (a PyObject*) */
    MachineFields machine;
} ShimState;

/* ------------------------------------------------------------- registry */

/* Every handle this binary handed out and not yet freed. A pointer is looked up here before it is
 * dereferenced, so a made-up or foreign pointer is refused without being touched. */
static pthread_mutex_t registry_lock = PTHREAD_MUTEX_INITIALIZER;
static ShimState **registry = NULL;
static size_t registry_len = 0, registry_cap = 0;

static int registry_add(ShimState *h)
{
    int ok = 1;
    pthread_mutex_lock(&registry_lock);
    if (registry_len == registry_cap) {
        size_t cap = registry_cap ? 2 * registry_cap : 16;
        ShimState **grown = realloc(registry, cap * sizeof(*grown));
        if (grown == NULL)
            ok = 0;
        else
            registry = grown, registry_cap = cap;
    }
    if (ok)
        registry[registry_len++] = h;
    pthread_mutex_unlock(&registry_lock);
    return ok;
}

/* The live handle that state is, or NULL; with take, it is also removed from the registry. */
static ShimState *registry_find(fmi2FMUstate state, int take)
{
    ShimState *found = NULL;
    size_t i;

    if (state == NULL)
        return NULL;
    pthread_mutex_lock(&registry_lock);
    for (i = registry_len; i-- > 0;) {
        if (registry[i] == (ShimState *)state) {
            found = registry[i];
            if (take)
                registry[i] = registry[--registry_len];
            break;
        }
    }
    pthread_mutex_unlock(&registry_lock);
    if (found != NULL && (found->magic != STATE_MAGIC || strcmp(found->guid, MODEL_GUID) != 0))
        found = NULL; /* cannot happen for a registered handle; checked so that it never reaches pythonfmu */
    return found;
}

static fmi2Status refuse(char *why, size_t why_size, const char *format, ...)
    __attribute__((format(printf, 3, 4)));

/* Write the message for the caller to log; the call is fmi2Error. */
static fmi2Status refuse(char *why, size_t why_size, const char *format, ...)
{
    va_list args;
    va_start(args, format);
    vsnprintf(why, why_size, format, args);
    va_end(args);
    return fmi2Error;
}

#define NOT_OURS "is not a state of this FMU (" MODEL_IDENTIFIER " " MODEL_GUID "): it must come from " \
                 "fmi2GetFMUstate or fmi2DeSerializeFMUstate of this FMU and not be freed"

static ShimState *new_handle(const void *owner, fmi2FMUstate inner_state, const MachineFields *machine)
{
    ShimState *h = calloc(1, sizeof(*h));
    if (h == NULL)
        return NULL;
    h->magic = STATE_MAGIC;
    h->guid = MODEL_GUID;
    h->owner = owner;
    h->inner = inner_state;
    h->machine = *machine;
    if (!registry_add(h)) {
        free(h);
        return NULL;
    }
    return h;
}

/* Replace h's pythonfmu state by fresh; the old one is given back to pythonfmu (it would leak it). */
static void replace_inner(fmi2Component inner_c, ShimState *h, fmi2FMUstate fresh)
{
    fmi2FMUstate old = h->inner;
    h->inner = fresh;
    if (old != NULL)
        inner.FreeFMUstate(inner_c, &old);
}

/* ----------------------------------------------------------- get / set / free */

fmi2Status fmu_state_get(fmi2Component inner_c, const void *owner, const MachineFields *now, fmi2FMUstate *state,
                         char *why, size_t why_size)
{
    fmi2FMUstate fresh = NULL;
    ShimState *h = NULL;
    fmi2Status status;

    if (state == NULL)
        return refuse(why, why_size, "fmi2GetFMUstate: argument FMUstate must not be NULL");
    if (*state != NULL && (h = registry_find(*state, 0)) == NULL)
        return refuse(why, why_size, "fmi2GetFMUstate: *FMUstate %p " NOT_OURS " (or NULL for a new state)",
                      *state);
    status = inner.GetFMUstate(inner_c, &fresh);
    if (status > fmi2Warning)
        return status;
    if (fresh == NULL)
        return refuse(why, why_size, "fmi2GetFMUstate: the model returned no state");
    if (h != NULL) { /* the standard's "copy into the existing state" */
        replace_inner(inner_c, h, fresh);
        h->owner = owner;
        h->machine = *now;
        return status;
    }
    if ((h = new_handle(owner, fresh, now)) == NULL) {
        inner.FreeFMUstate(inner_c, &fresh);
        return refuse(why, why_size, "fmi2GetFMUstate: out of memory");
    }
    *state = h;
    return status;
}

fmi2Status fmu_state_set(fmi2Component inner_c, fmi2FMUstate state, MachineFields *restored, char *why,
                         size_t why_size)
{
    ShimState *h;
    fmi2Status status;

    if (state == NULL)
        return refuse(why, why_size, "fmi2SetFMUstate: argument FMUstate must not be NULL");
    if ((h = registry_find(state, 0)) == NULL)
        return refuse(why, why_size, "fmi2SetFMUstate: %p " NOT_OURS, state);
    status = inner.SetFMUstate(inner_c, h->inner);
    if (status <= fmi2Warning && restored != NULL)
        *restored = h->machine;
    return status;
}

fmi2Status fmu_state_free(fmi2Component inner_c, fmi2FMUstate *state, char *why, size_t why_size)
{
    ShimState *h;
    fmi2FMUstate old;

    if (state == NULL || *state == NULL) /* the standard: nothing to do */
        return fmi2OK;
    if ((h = registry_find(*state, 1)) == NULL)
        return refuse(why, why_size, "fmi2FreeFMUstate: %p " NOT_OURS, *state);
    old = h->inner;
    h->magic = 0;
    free(h);
    *state = NULL; /* pythonfmu does not: a second free by the host is then a no-op */
    return old != NULL ? inner.FreeFMUstate(inner_c, &old) : fmi2OK;
}

/* ------------------------------------------------------------- serialization */

static uint32_t crc32_ieee(const unsigned char *p, size_t n)
{
    uint32_t crc = 0xFFFFFFFFu;
    int k;

    while (n--) {
        crc ^= *p++;
        for (k = 0; k < 8; k++)
            crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
    }
    return ~crc;
}

static void put_le(unsigned char *p, uint64_t v, int n)
{
    int i;
    for (i = 0; i < n; i++)
        p[i] = (unsigned char)(v >> (8 * i));
}

static uint64_t get_le(const unsigned char *p, int n)
{
    uint64_t v = 0;
    int i;
    for (i = n; i-- > 0;)
        v = (v << 8) | p[i];
    return v;
}

static uint64_t double_bits(double x)
{
    uint64_t v;
    memcpy(&v, &x, sizeof(v));
    return v;
}

static double bits_double(uint64_t v)
{
    double x;
    memcpy(&x, &v, sizeof(x));
    return x;
}

/* pythonfmu's serialized size of h's state. */
static fmi2Status inner_size(fmi2Component inner_c, ShimState *h, size_t *n, char *why, size_t why_size,
                             const char *fname)
{
    fmi2Status status = inner.SerializedFMUstateSize(inner_c, h->inner, n);
    if (status <= fmi2Warning && *n > SIZE_MAX - HEADER_LEN - TRAILER_LEN)
        return refuse(why, why_size, "%s: the model's state is too large to serialize", fname);
    return status;
}

fmi2Status fmu_state_serialized_size(fmi2Component inner_c, fmi2FMUstate state, size_t *size, char *why,
                                     size_t why_size)
{
    ShimState *h;
    fmi2Status status;
    size_t n = 0;

    if (size == NULL)
        return refuse(why, why_size, "fmi2SerializedFMUstateSize: argument size must not be NULL");
    if ((h = registry_find(state, 0)) == NULL)
        return refuse(why, why_size, "fmi2SerializedFMUstateSize: FMUstate %p " NOT_OURS, state);
    status = inner_size(inner_c, h, &n, why, why_size, "fmi2SerializedFMUstateSize");
    if (status <= fmi2Warning)
        *size = HEADER_LEN + n + TRAILER_LEN;
    return status;
}

fmi2Status fmu_state_serialize(fmi2Component inner_c, fmi2FMUstate state, fmi2Byte bytes[], size_t size,
                               char *why, size_t why_size)
{
    unsigned char *out = (unsigned char *)bytes;
    ShimState *h;
    fmi2Status status, inner_status;
    size_t n = 0;

    if (bytes == NULL)
        return refuse(why, why_size, "fmi2SerializeFMUstate: argument serializedState must not be NULL");
    if ((h = registry_find(state, 0)) == NULL)
        return refuse(why, why_size, "fmi2SerializeFMUstate: FMUstate %p " NOT_OURS, state);
    status = inner_size(inner_c, h, &n, why, why_size, "fmi2SerializeFMUstate");
    if (status > fmi2Warning)
        return status;
    if (size != HEADER_LEN + n + TRAILER_LEN)
        return refuse(why, why_size, "fmi2SerializeFMUstate: size = %zu, but this state serializes to %zu bytes "
                      "(fmi2SerializedFMUstateSize)", size, HEADER_LEN + n + TRAILER_LEN);
    /* exactly n: pythonfmu copies as many bytes as it is told, whatever its own length */
    inner_status = inner.SerializeFMUstate(inner_c, h->inner, (fmi2Byte *)out + HEADER_LEN, n);
    if (inner_status > fmi2Warning)
        return inner_status;
    memcpy(out, ENVELOPE_MAGIC, 8);
    memcpy(out + 8, MODEL_GUID, GUID_LEN);
    put_le(out + 46, (uint32_t)h->machine.sm_state, 4);
    put_le(out + 50, double_bits(h->machine.t_next), 8);
    put_le(out + 58, double_bits(h->machine.stop), 8);
    put_le(out + 66, (uint64_t)n, 8);
    put_le(out + HEADER_LEN + n, crc32_ieee(out, HEADER_LEN + n), 4);
    return inner_status > status ? inner_status : status;
}

fmi2Status fmu_state_deserialize(fmi2Component inner_c, const void *owner, const fmi2Byte bytes[], size_t size,
                                 fmi2FMUstate *state, char *why, size_t why_size)
{
    const unsigned char *in = (const unsigned char *)bytes;
    fmi2FMUstate fresh = NULL;
    MachineFields machine;
    ShimState *h = NULL;
    fmi2Status status;
    uint32_t crc, expected;
    uint64_t n;

    if (bytes == NULL)
        return refuse(why, why_size, "fmi2DeSerializeFMUstate: argument serializedState must not be NULL");
    if (state == NULL)
        return refuse(why, why_size, "fmi2DeSerializeFMUstate: argument FMUstate must not be NULL");
    if (*state != NULL && (h = registry_find(*state, 0)) == NULL)
        return refuse(why, why_size, "fmi2DeSerializeFMUstate: *FMUstate %p " NOT_OURS " (or NULL for a new "
                      "state)", *state);
    if (size < HEADER_LEN + TRAILER_LEN)
        return refuse(why, why_size, "fmi2DeSerializeFMUstate: %zu bytes are not a serialized state of this FMU "
                      "(too short: at least %d)", size, HEADER_LEN + TRAILER_LEN);
    if (memcmp(in, ENVELOPE_MAGIC, 8) != 0)
        return refuse(why, why_size, "fmi2DeSerializeFMUstate: the bytes are not a serialized state of an "
                      "abs-cosim FMU (they do not start with " ENVELOPE_MAGIC ")");
    if (memcmp(in + 8, MODEL_GUID, GUID_LEN) != 0) {
        char guid[GUID_LEN + 1];
        int i;
        for (i = 0; i < GUID_LEN; i++) /* the host's bytes: printed, never used as a format */
            guid[i] = (in[8 + i] >= 0x20 && in[8 + i] < 0x7f) ? (char)in[8 + i] : '?';
        guid[GUID_LEN] = '\0';
        return refuse(why, why_size, "fmi2DeSerializeFMUstate: serialized state of another FMU (GUID %s); "
                      "this FMU is " MODEL_IDENTIFIER " " MODEL_GUID, guid);
    }
    crc = (uint32_t)get_le(in + size - TRAILER_LEN, 4);
    expected = crc32_ieee(in, size - TRAILER_LEN);
    if (crc != expected)
        return refuse(why, why_size, "fmi2DeSerializeFMUstate: the serialized state is corrupted (CRC-32 "
                      "%08" PRIx32 ", its bytes give %08" PRIx32 ")", crc, expected);
    n = get_le(in + 66, 8);
    if (n != size - HEADER_LEN - TRAILER_LEN)
        return refuse(why, why_size, "fmi2DeSerializeFMUstate: the envelope says %" PRIu64 " bytes of model "
                      "state, but %zu are given", n, size - HEADER_LEN - TRAILER_LEN);
    machine.sm_state = (int)(uint32_t)get_le(in + 46, 4);
    machine.t_next = bits_double(get_le(in + 50, 8));
    machine.stop = bits_double(get_le(in + 58, 8));

    status = inner.DeSerializeFMUstate(inner_c, (const fmi2Byte *)in + HEADER_LEN, (size_t)n, &fresh);
    if (status > fmi2Warning)
        return status;
    if (fresh == NULL)
        return refuse(why, why_size, "fmi2DeSerializeFMUstate: the model returned no state");
    if (h != NULL) { /* reuse the host's existing state */
        replace_inner(inner_c, h, fresh);
        h->owner = owner;
        h->machine = machine;
        return status;
    }
    if ((h = new_handle(owner, fresh, &machine)) == NULL) {
        inner.FreeFMUstate(inner_c, &fresh);
        return refuse(why, why_size, "fmi2DeSerializeFMUstate: out of memory");
    }
    *state = h;
    return status;
}
