/*
 * python_loader.c - Python and pythonfmu's library, loaded once per process (see shim.h).
 */
#include "shim.h"

#include <dlfcn.h>
#include <link.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <wchar.h>

/* The shim loads once per process, whichever thread instantiates first. */
static pthread_mutex_t load_lock = PTHREAD_MUTEX_INITIALIZER;

/* ----------------------------------------------------------------- python */

#define ENVIRONMENT_FILE "resources/python-environment.txt"

/* Copy the value of "key=value" in the environment file into out. */
static int environment_value(const char *file, const char *key, char *out, size_t out_size)
{
    FILE *f = fopen(file, "r");
    char line[4096];
    size_t key_len = strlen(key);
    int found = 0;

    if (f == NULL)
        return 0;
    while (!found && fgets(line, sizeof(line), f) != NULL) {
        if (strncmp(line, key, key_len) == 0 && line[key_len] == '=') {
            line[strcspn(line, "\r\n")] = '\0';
            snprintf(out, out_size, "%s", line + key_len + 1);
            found = out[0] != '\0';
        }
    }
    fclose(f);
    return found;
}

/* Python versions this shim can start (Py_SetProgramName: 3.8 to 3.12), newest first: the
 * fallback's order after the recorded version. */
static const char *const SUPPORTED_VERSIONS[] = {"3.12", "3.11", "3.10", "3.9", "3.8"};

/* What the loader did that the importer should know (which Python it used instead of the recorded
 * one): given to every instance's logger as a warning at fmi2Instantiate. "" when nothing. */
static char python_note_text[9000];

const char *python_note(void)
{
    return python_note_text;
}

/* The file a dlopen'ed library came from (its soname resolved by the dynamic loader). */
static void library_path(void *lib, char *out, size_t out_size)
{
    struct link_map *map = NULL;

    if (dlinfo(lib, RTLD_DI_LINKMAP, &map) == 0 && map != NULL && map->l_name != NULL && map->l_name[0])
        snprintf(out, out_size, "%s", map->l_name);
}

/* The interpreter that goes with a libpython at lib_path, as program name: <prefix>/bin/python<version>
 * for the lib in <prefix>/lib (pyenv, python.org builds) or <prefix>/lib/<multiarch> (Debian); else the
 * bare name, and Python finds its prefix from its compiled-in one. */
static void executable_for(const char *lib_path, const char *version, char *out, size_t out_size)
{
    char dir[4096];
    char *slash;
    int up;

    snprintf(dir, sizeof(dir), "%s", lib_path);
    for (up = 0; up < 3; up++) {
        if ((slash = strrchr(dir, '/')) == NULL)
            break;
        *slash = '\0'; /* up 0: the lib's folder; 1: its parent; 2: the grandparent */
        if (up > 0) {
            snprintf(out, out_size, "%s/bin/python%s", dir, version);
            if (access(out, X_OK) == 0)
                return;
        }
    }
    snprintf(out, out_size, "python%s", version);
}

/* Try one libpython: returns the handle with its file and its interpreter, or NULL. */
static void *open_libpython(const char *name, const char *version, char *libpython, size_t lib_size,
                            char *executable, size_t exe_size)
{
    void *lib = dlopen(name, RTLD_NOW | RTLD_GLOBAL);

    if (lib == NULL)
        return NULL;
    snprintf(libpython, lib_size, "%s", name);
    library_path(lib, libpython, lib_size);
    executable_for(libpython, version, executable, exe_size);
    return lib;
}

/* The recorded environment is missing: a libpython of this machine instead. $ABS_FMU_LIBPYTHON if set
 * (that one or none); else libpython<recorded major.minor>.so.1.0 on the library path, then the other
 * supported versions, newest first. The FMU's Python needs only the standard library and what it carries
 * in resources/ (pythonfmu, abs_fmu, abs_physics); an FMU that needs more (numpy: the distributed tire)
 * fails in its import with the note below in the log before it. */
static void *fallback_libpython(const char *recorded, const char *file, char *libpython, size_t lib_size,
                                char *executable, size_t exe_size, char *why, size_t why_size)
{
    const char *chosen = getenv("ABS_FMU_LIBPYTHON");
    char version[16] = "", name[64];
    const char *dot;
    void *lib = NULL;
    size_t i, n;

    /* "3.11.7" -> "3.11" */
    dot = strchr(recorded, '.');
    dot = dot ? strchr(dot + 1, '.') : NULL;
    n = dot ? (size_t)(dot - recorded) : strlen(recorded);
    if (n < sizeof(version))
        memcpy(version, recorded, n), version[n] = '\0';

    if (chosen != NULL && chosen[0] != '\0') {
        const char *base = strrchr(chosen, '/');
        const char *v = strstr(base ? base : chosen, "libpython");
        char chosen_version[16] = "";

        if (v != NULL) /* "libpython3.11.so.1.0" -> "3.11" */
            sscanf(v, "libpython%15[0-9.]", chosen_version);
        n = strlen(chosen_version);
        if (n > 0 && chosen_version[n - 1] == '.')
            chosen_version[n - 1] = '\0';
        lib = open_libpython(chosen, chosen_version[0] ? chosen_version : version, libpython, lib_size,
                             executable, exe_size);
        if (lib == NULL)
            snprintf(why, why_size, "the Python environment this FMU was built with is missing (%s), and "
                     "ABS_FMU_LIBPYTHON=%s cannot be loaded: %s", file, chosen, dlerror());
        return lib;
    }
    if (version[0] != '\0') {
        snprintf(name, sizeof(name), "libpython%s.so.1.0", version);
        lib = open_libpython(name, version, libpython, lib_size, executable, exe_size);
    }
    for (i = 0; lib == NULL && i < sizeof(SUPPORTED_VERSIONS) / sizeof(*SUPPORTED_VERSIONS); i++) {
        if (strcmp(SUPPORTED_VERSIONS[i], version) == 0)
            continue;
        snprintf(name, sizeof(name), "libpython%s.so.1.0", SUPPORTED_VERSIONS[i]);
        lib = open_libpython(name, SUPPORTED_VERSIONS[i], libpython, lib_size, executable, exe_size);
    }
    if (lib == NULL)
        snprintf(why, why_size, "the Python environment this FMU was built with is missing (%s), and this "
                 "machine has no libpython of Python 3.8 to 3.12 on its library path: install one (Debian: "
                 "apt install libpython3-dev or libpython%s), point ABS_FMU_LIBPYTHON at one, rebuild the FMU "
                 "with build_fmu.py in an environment of this machine, or load it from a Python process",
                 file, version[0] ? version : "3.11");
    return lib;
}

/* Make sure an initialised Python runs in this process before pythonfmu's
 * library loads. fmu_root is the FMU's unpacked folder.
 *
 * A host that runs Python (FMPy, libcosimpy) already exports the C API
 * globally: pythonfmu uses that interpreter and nothing is done here. Otherwise
 * the recorded libpython is loaded with RTLD_GLOBAL -- the extension modules
 * Python imports are not linked to libpython and resolve its symbols in the
 * global scope -- and initialised the way `executable` would start: its
 * pyvenv.cfg and site-packages, not whatever `python3` comes first on PATH.
 * Where that environment is missing (the FMU was copied to another machine, or
 * its build venv was deleted), a libpython of this machine is used instead
 * (fallback_libpython) and a note says which. PYTHON* environment variables and
 * the user site are ignored. The interpreter is never finalised: CPython with
 * numpy cannot be initialised twice in one process. */
static int load_python(const char *fmu_root, char *why, size_t why_size)
{
    typedef int is_initialized_t(void);
    typedef wchar_t *decode_locale_t(const char *, size_t *);
    typedef void set_program_name_t(const wchar_t *);
    typedef void initialize_ex_t(int);
    typedef void *save_thread_t(void);
    char file[4200], libpython[4096], executable[4096], version[64] = "";
    char recorded_exe[4096] = "", recorded_lib[4096] = "";
    is_initialized_t *is_initialized;
    decode_locale_t *decode_locale;
    set_program_name_t *set_program_name;
    initialize_ex_t *initialize_ex;
    save_thread_t *save_thread;
    wchar_t *program;
    int *flag;
    void *lib = NULL;

    *(void **)&is_initialized = dlsym(RTLD_DEFAULT, "Py_IsInitialized");
    if (is_initialized != NULL && is_initialized())
        return 1;

    snprintf(file, sizeof(file), "%s/%s", fmu_root, ENVIRONMENT_FILE);
    if (!environment_value(file, "libpython", recorded_lib, sizeof(recorded_lib)) ||
        !environment_value(file, "executable", recorded_exe, sizeof(recorded_exe))) {
        snprintf(why, why_size, "this process runs no Python and %s does not name the Python "
                 "environment to use (libpython=, executable=): rebuild the FMU with build_fmu.py", file);
        return 0;
    }
    environment_value(file, "version", version, sizeof(version));
    if (access(recorded_exe, X_OK) == 0 && (lib = dlopen(recorded_lib, RTLD_NOW | RTLD_GLOBAL)) != NULL) {
        snprintf(libpython, sizeof(libpython), "%s", recorded_lib);
        snprintf(executable, sizeof(executable), "%s", recorded_exe);
    } else {
        char where[8400];

        snprintf(where, sizeof(where), "%s, recorded in %s",
                 access(recorded_exe, X_OK) != 0 ? recorded_exe : recorded_lib, file);
        lib = fallback_libpython(version, where, libpython, sizeof(libpython), executable, sizeof(executable),
                                 why, why_size);
        if (lib == NULL)
            return 0;
        snprintf(python_note_text, sizeof(python_note_text), "the Python environment this FMU was built with "
                 "is missing (%s, Python %s): using %s (as %s) found on this machine; a module this FMU needs "
                 "beyond the standard library and its resources/ must be installed for that Python",
                 where, version[0] ? version : "?", libpython, executable);
    }
    *(void **)&is_initialized = dlsym(lib, "Py_IsInitialized");
    *(void **)&decode_locale = dlsym(lib, "Py_DecodeLocale");
    *(void **)&set_program_name = dlsym(lib, "Py_SetProgramName");
    *(void **)&initialize_ex = dlsym(lib, "Py_InitializeEx");
    *(void **)&save_thread = dlsym(lib, "PyEval_SaveThread");
    if (!is_initialized || !decode_locale || !set_program_name || !initialize_ex || !save_thread) {
        snprintf(why, why_size, "%s lacks the Python C API this FMU uses (Py_SetProgramName: Python 3.8 "
                 "to 3.12)", libpython);
        return 0;
    }
    if (is_initialized())
        return 1;
    if ((program = decode_locale(executable, NULL)) == NULL) {
        snprintf(why, why_size, "cannot decode the Python executable's path %s", executable);
        return 0;
    }
    if ((flag = (int *)dlsym(lib, "Py_IgnoreEnvironmentFlag")) != NULL)
        *flag = 1;
    if ((flag = (int *)dlsym(lib, "Py_NoUserSiteDirectory")) != NULL)
        *flag = 1;
    set_program_name(program); /* kept: Python holds on to it */
    initialize_ex(0);          /* 0: the host keeps its signal handlers */
    save_thread();             /* release the GIL; pythonfmu takes it per call */
    return 1;
}

/* ------------------------------------------------------------------ inner */

InnerFunctions inner;


static void *inner_library = NULL;

/* pythonfmu 0.7.0's __attribute__((destructor)) onLibraryUnload() resets its
 * static std::shared_ptr<PyState>. If the library is still loaded at exit()
 * -- always the case for the first copy (its STB_GNU_UNIQUE symbols make it
 * NODELETE) and, without this handler, for every copy -- that shared_ptr was
 * already destroyed by the C++ static destructors (__cxa_atexit), so the reset
 * decrements a freed control block: heap corruption ("corrupted double-linked
 * list"). Registered with atexit() after the dlopen, this handler runs before
 * those destructors (at exit, or when this library is dlclosed): it releases
 * the PyState while the shared_ptr is alive, then unloads the library. */
static void unload_inner(void)
{
    void (*finalize)(void);

    if (inner_library == NULL)
        return;
    pool_drain(); /* the idle components of pool.c, while pythonfmu can still free them */
    *(void **)&finalize = dlsym(inner_library, "finalizePythonInterpreter");
    if (finalize != NULL)
        finalize();
    dlclose(inner_library);
    inner_library = NULL;
    memset(&inner, 0, sizeof(inner));
}

/* Load Python if needed, then <dir of this library>/<this library's stem>-pythonfmu.so, once. */
static int load_inner_locked(char *why, size_t why_size)
{
    Dl_info info;
    char path[4096], root[4096];
    const char *dot;
    char *slash;
    size_t stem;
    int up;

    if (inner_library != NULL)
        return 1;
    if (dladdr((void *)&load_inner_locked, &info) == 0 || info.dli_fname == NULL) {
        snprintf(why, why_size, "cannot locate the FMU binary (dladdr failed)");
        return 0;
    }
    dot = strrchr(info.dli_fname, '.');
    stem = dot ? (size_t)(dot - info.dli_fname) : strlen(info.dli_fname);
    if (stem + sizeof("-pythonfmu.so") > sizeof(path)) {
        snprintf(why, why_size, "FMU path too long");
        return 0;
    }
    memcpy(path, info.dli_fname, stem);
    strcpy(path + stem, "-pythonfmu.so");

    /* The FMU's root: this library is <root>/binaries/<platform>/<model>.so. */
    snprintf(root, sizeof(root), "%s", info.dli_fname);
    for (up = 0; up < 3; up++) {
        if ((slash = strrchr(root, '/')) == NULL)
            break;
        *slash = '\0';
    }
    if (up < 3) /* loaded by a relative path: binaries/<platform>/<model>.so */
        snprintf(root, sizeof(root), ".");
    if (!load_python(root, why, why_size))
        return 0;

    inner_library = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (inner_library == NULL) {
        snprintf(why, why_size, "cannot load %s: %s", path, dlerror());
        return 0;
    }
#define RESOLVE(name)                                                         \
    inner.name = (fmi2##name##TYPE *)dlsym(inner_library, "fmi2" #name);     \
    if (inner.name == NULL) {                                                 \
        snprintf(why, why_size, "%s lacks fmi2" #name, path);                 \
        unload_inner();                                                       \
        return 0;                                                             \
    }
    INNER_FUNCTIONS(RESOLVE)
#undef RESOLVE
    if (atexit(unload_inner) != 0) {
        snprintf(why, why_size, "cannot register the unload handler");
        unload_inner();
        return 0;
    }
    return 1;
}

int load_inner(char *why, size_t why_size)
{
    int ok;

    pthread_mutex_lock(&load_lock);
    ok = load_inner_locked(why, why_size);
    pthread_mutex_unlock(&load_lock);
    return ok;
}
