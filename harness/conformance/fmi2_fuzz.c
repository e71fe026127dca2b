/*
 * fmi2_fuzz.c - the fuzz suite's C driver: runs a call script (see fuzz_calls.py) from stdin against an
 * FMU's binary in a process that runs no Python, as a C importer would (dlopen with RTLD_LOCAL).
 *
 * Header lines "fmu x:HEXDIR MODEL GUID" (the FMU under test) and "other x:HEXDIR MODEL GUID" (an FMU
 * whose states are foreign to it), then one call per line. For each call the driver prints the log
 * messages it receives ("L STATUS TEXT") and then "R INDEX STATUS VALUES..." and flushes, so the
 * parent sees which call a crash or a hang was in. The same script runs in fuzz_driver.py (FMPy).
 */

#define _GNU_SOURCE
#include <dlfcn.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#define MAX_TOKENS 4096
#define MAX_SLOTS 16
#define LINE_MAX_BYTES (1 << 22)

typedef struct {
    void *dl;
    char dir[4096], model[256], guid[256];
#define X(name) fmi2##name##TYPE *name;
    X(Instantiate) X(FreeInstance) X(SetupExperiment) X(EnterInitializationMode) X(ExitInitializationMode)
    X(Terminate) X(Reset) X(DoStep) X(SetDebugLogging) X(GetReal) X(SetReal) X(GetInteger) X(SetInteger)
    X(GetBoolean) X(SetBoolean) X(GetString) X(SetString) X(GetFMUstate) X(SetFMUstate) X(FreeFMUstate)
    X(SerializedFMUstateSize) X(SerializeFMUstate) X(DeSerializeFMUstate)
#undef X
} Lib;

static Lib lib, other;
static int have_lib, have_other;
static fmi2Component comp, other_comp;
static fmi2FMUstate slots[MAX_SLOTS];
static unsigned char *buffer;
static size_t buffer_size;

static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status, fmi2String category,
                   fmi2String message, ...)
{
    char text[8192];
    va_list args;
    (void)env; (void)instance; (void)category;
    if (message == NULL) {
        printf("L %d \n", (int)status);
        return;
    }
    va_start(args, message);
    vsnprintf(text, sizeof(text), message, args);  /* a C importer formats the message like this */
    va_end(args);
    printf("L %d ", (int)status);
    for (const char *p = text; *p; p++)  /* one line per message, as the FMPy driver writes it */
        fputs(*p == '\n' ? " | " : *p == '\r' ? " " : (char[2]){*p, 0}, stdout);
    putchar('\n');
    fflush(stdout);
}

static fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};

/* "x:HEX" -> bytes (malloc'd, NUL-terminated, *n the length); "NULL" -> NULL */
static unsigned char *unhex(const char *token, size_t *n)
{
    size_t len, i;
    unsigned char *out;
    if (strcmp(token, "NULL") == 0 || strncmp(token, "x:", 2) != 0)
        return NULL;
    token += 2;
    len = strlen(token) / 2;
    out = calloc(len + 1, 1);
    for (i = 0; i < len; i++) {
        unsigned v;
        sscanf(token + 2 * i, "%2x", &v);
        out[i] = (unsigned char)v;
    }
    if (n)
        *n = len;
    return out;
}

static int load(Lib *l, char **tok)
{
    char path[4400];
    unsigned char *dir = unhex(tok[1], NULL);
    snprintf(l->dir, sizeof(l->dir), "%s", dir ? (char *)dir : "");
    free(dir);
    snprintf(l->model, sizeof(l->model), "%s", tok[2]);
    snprintf(l->guid, sizeof(l->guid), "%s", tok[3]);
    snprintf(path, sizeof(path), "%s/binaries/linux64/%s.so", l->dir, l->model);
    if ((l->dl = dlopen(path, RTLD_NOW | RTLD_LOCAL)) == NULL) {
        fprintf(stderr, "fmi2_fuzz: %s\n", dlerror());
        return 0;
    }
#define X(name) if ((*(void **)&l->name = dlsym(l->dl, "fmi2" #name)) == NULL) { \
        fprintf(stderr, "fmi2_fuzz: no fmi2" #name "\n"); return 0; }
    X(Instantiate) X(FreeInstance) X(SetupExperiment) X(EnterInitializationMode) X(ExitInitializationMode)
    X(Terminate) X(Reset) X(DoStep) X(SetDebugLogging) X(GetReal) X(SetReal) X(GetInteger) X(SetInteger)
    X(GetBoolean) X(SetBoolean) X(GetString) X(SetString) X(GetFMUstate) X(SetFMUstate) X(FreeFMUstate)
    X(SerializedFMUstateSize) X(SerializeFMUstate) X(DeSerializeFMUstate)
#undef X
    return 1;
}

static fmi2Component instantiate_default(Lib *l)
{
    char uri[4200];
    snprintf(uri, sizeof(uri), "file://%s/resources", l->dir);
    return l->Instantiate("fuzz", fmi2CoSimulation, l->guid, uri, &callbacks, fmi2False, fmi2False);
}

/* A new or freed instance has no states and no serialized bytes (as the FMPy driver and the judge say). */
static void forget_states(void)
{
    memset(slots, 0, sizeof(slots));
    free(buffer);
    buffer = NULL;
    buffer_size = 0;
}

static int slot_of(const char *token)
{
    int k = atoi(token);
    return k < 0 ? 0 : k % MAX_SLOTS;
}

static int serialize(Lib *l, fmi2Component c, fmi2FMUstate state, char *values)
{
    size_t size = 0;
    int st = l->SerializedFMUstateSize(c, state, &size);
    if (st > fmi2Warning)
        return st;
    if (size > ((size_t)1 << 30))
        return fmi2Error;
    unsigned char *out = calloc(size ? size : 1, 1);
    st = l->SerializeFMUstate(c, state, (fmi2Byte *)out, size);
    if (st <= fmi2Warning) {
        free(buffer);
        buffer = out;
        buffer_size = size;
    } else {
        free(out);
    }
    sprintf(values, " %zu", size);
    return st;
}

static int values_call(char op, const char *kind, char **tok, int ntok, char *values, size_t room)
{
    size_t nvr = op == 'g' ? (size_t)ntok : (size_t)ntok / 2, i, used = 0;
    fmi2ValueReference *vr = nvr ? calloc(nvr, sizeof(*vr)) : NULL;
    int st;
    for (i = 0; i < nvr; i++)
        vr[i] = (fmi2ValueReference)strtoul(tok[op == 'g' ? i : 2 * i], NULL, 10);
    values[0] = '\0';
    if (kind[0] == 'R') {
        fmi2Real *v = nvr ? calloc(nvr, sizeof(*v)) : NULL;
        if (op == 's')
            for (i = 0; i < nvr; i++)
                v[i] = strtod(tok[2 * i + 1], NULL);
        st = op == 'g' ? lib.GetReal(comp, vr, nvr, v) : lib.SetReal(comp, vr, nvr, v);
        for (i = 0; op == 'g' && i < nvr && used + 32 < room; i++)
            used += (size_t)snprintf(values + used, room - used, " %.17g", v[i]);
        free(v);
    } else if (kind[0] == 'I' || kind[0] == 'B') {
        fmi2Integer *v = nvr ? calloc(nvr, sizeof(*v)) : NULL;  /* fmi2Boolean is an int as well */
        if (op == 's')
            for (i = 0; i < nvr; i++)
                v[i] = (fmi2Integer)strtol(tok[2 * i + 1], NULL, 10);
        if (kind[0] == 'I')
            st = op == 'g' ? lib.GetInteger(comp, vr, nvr, v) : lib.SetInteger(comp, vr, nvr, v);
        else
            st = op == 'g' ? lib.GetBoolean(comp, vr, nvr, v) : lib.SetBoolean(comp, vr, nvr, v);
        for (i = 0; op == 'g' && i < nvr && used + 16 < room; i++)
            used += (size_t)snprintf(values + used, room - used, " %d", (int)v[i]);
        free(v);
    } else {
        fmi2String *v = nvr ? calloc(nvr, sizeof(*v)) : NULL;
        if (op == 's')
            for (i = 0; i < nvr; i++)
                v[i] = (fmi2String)unhex(tok[2 * i + 1], NULL);
        st = op == 'g' ? lib.GetString(comp, vr, nvr, v) : lib.SetString(comp, vr, nvr, v);
        for (i = 0; i < nvr; i++) {
            if (op == 'g' && used + 8 < room) {
                if (v[i] == NULL) {
                    used += (size_t)snprintf(values + used, room - used, " NULL");
                } else {
                    used += (size_t)snprintf(values + used, room - used, " x:");
                    for (const unsigned char *p = (const unsigned char *)v[i]; *p && used + 4 < room; p++)
                        used += (size_t)snprintf(values + used, room - used, "%02x", *p);
                }
            } else if (op == 's') {
                free((void *)v[i]);
            }
        }
        free(v);
    }
    free(vr);
    return st;
}

/* Runs one call; returns its status, or 999 for "not made" (no component). */
static int run(char **tok, int ntok, char *values, size_t room)
{
    const char *n = tok[0];
    values[0] = '\0';
    if (strcmp(n, "instantiate") == 0) {
        char uri[4200];
        unsigned char *name = strcmp(tok[1], "-") ? unhex(tok[1], NULL) : (unsigned char *)strdup("fuzz");
        unsigned char *guid = strcmp(tok[2], "-") ? unhex(tok[2], NULL) : (unsigned char *)strdup(lib.guid);
        unsigned char *loc;
        snprintf(uri, sizeof(uri), "file://%s/resources", lib.dir);
        loc = strcmp(tok[3], "-") ? unhex(tok[3], NULL) : (unsigned char *)strdup(uri);
        comp = lib.Instantiate((char *)name, (fmi2Type)atoi(tok[4]), (char *)guid, (char *)loc, &callbacks,
                               fmi2False, fmi2False);
        free(name); free(guid); free(loc);
        forget_states();
        return comp ? 0 : -1;
    }
    if (strcmp(n, "otherState") == 0 || strcmp(n, "otherBytes") == 0) {
        fmi2FMUstate state = NULL;
        int st;
        if (!have_other)
            return 999;
        if (other_comp == NULL) {
            other_comp = instantiate_default(&other);
            if (other_comp == NULL)
                return 999;
            other.SetupExperiment(other_comp, fmi2False, 0.0, 0.0, fmi2False, 0.0);
            other.EnterInitializationMode(other_comp);
            other.ExitInitializationMode(other_comp);
        }
        st = other.GetFMUstate(other_comp, &state);
        if (n[5] == 'S') {
            slots[slot_of(tok[1])] = state;
            return st;
        }
        return serialize(&other, other_comp, state, values);
    }
    if (comp == NULL)
        return 999;
    if (strcmp(n, "free") == 0) {
        lib.FreeInstance(comp);
        comp = NULL;
        forget_states();
        return 0;
    }
    if (strcmp(n, "setupExperiment") == 0)
        return lib.SetupExperiment(comp, atoi(tok[1]), strtod(tok[2], NULL), strtod(tok[3], NULL), atoi(tok[4]),
                                   strtod(tok[5], NULL));
    if (strcmp(n, "enterInit") == 0) return lib.EnterInitializationMode(comp);
    if (strcmp(n, "exitInit") == 0) return lib.ExitInitializationMode(comp);
    if (strcmp(n, "terminate") == 0) return lib.Terminate(comp);
    if (strcmp(n, "reset") == 0) return lib.Reset(comp);
    if (strcmp(n, "doStep") == 0)
        return lib.DoStep(comp, strtod(tok[1], NULL), strtod(tok[2], NULL), fmi2True);
    if (strcmp(n, "setDebugLogging") == 0) {
        size_t ncat = (size_t)(ntok - 2), i;
        fmi2String *cats = ncat ? calloc(ncat, sizeof(*cats)) : NULL;
        int st;
        for (i = 0; i < ncat; i++)
            cats[i] = (fmi2String)unhex(tok[2 + i], NULL);
        st = lib.SetDebugLogging(comp, atoi(tok[1]), ncat, cats);
        for (i = 0; i < ncat; i++)
            free((void *)cats[i]);
        free(cats);
        return st;
    }
    if ((strncmp(n, "get", 3) == 0 || strncmp(n, "set", 3) == 0) &&
        (!strcmp(n + 3, "Real") || !strcmp(n + 3, "Integer") || !strcmp(n + 3, "Boolean") || !strcmp(n + 3, "String")))
        return values_call(n[0], n + 3, tok + 1, ntok - 1, values, room);
    if (strcmp(n, "getState") == 0) return lib.GetFMUstate(comp, &slots[slot_of(tok[1])]);
    if (strcmp(n, "setState") == 0) return lib.SetFMUstate(comp, slots[slot_of(tok[1])]);
    if (strcmp(n, "freeState") == 0) return lib.FreeFMUstate(comp, &slots[slot_of(tok[1])]);
    if (strcmp(n, "serialize") == 0) return serialize(&lib, comp, slots[slot_of(tok[1])], values);
    if (strcmp(n, "deserialize") == 0) {
        size_t size = 0;
        unsigned char *data;
        int st;
        if (strcmp(tok[2], "buffer") == 0 || strcmp(tok[2], "truncated") == 0) {
            size = buffer_size - (tok[2][0] == 't' && buffer_size > 0);
            data = malloc(size ? size : 1);
            if (size)
                memcpy(data, buffer, size);
        } else {
            data = unhex(tok[2], &size);
            if (data == NULL)
                data = calloc(1, 1);
        }
        st = lib.DeSerializeFMUstate(comp, (const fmi2Byte *)data, size, &slots[slot_of(tok[1])]);
        free(data);
        return st;
    }
    fprintf(stderr, "fmi2_fuzz: unknown call %s\n", n);
    exit(2);
}

int main(void)
{
    char *line = malloc(LINE_MAX_BYTES), *values = malloc(LINE_MAX_BYTES), *tok[MAX_TOKENS];
    int index = 0;
    while (fgets(line, LINE_MAX_BYTES, stdin)) {
        int ntok = 0, st;
        for (char *t = strtok(line, " \t\r\n"); t && ntok < MAX_TOKENS; t = strtok(NULL, " \t\r\n"))
            tok[ntok++] = t;
        if (ntok == 0)
            continue;
        if (strcmp(tok[0], "fmu") == 0 || strcmp(tok[0], "other") == 0) {
            int is_fmu = tok[0][0] == 'f';
            if (ntok < 4 || !load(is_fmu ? &lib : &other, tok))
                return 2;
            *(is_fmu ? &have_lib : &have_other) = 1;
            continue;
        }
        if (!have_lib)
            return 2;
        st = run(tok, ntok, values, LINE_MAX_BYTES);
        if (st == 999)
            printf("R %d skip\n", index);
        else
            printf("R %d %d%s\n", index, st, values);
        fflush(stdout);
        index++;
    }
    return 0;
}
