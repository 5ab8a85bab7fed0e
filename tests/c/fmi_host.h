/*
 * What the C hosts of tests/c share: PASS/FAIL checks, the FMI 2.0 API loaded with dlopen (or
 * LoadLibrary on Windows), attribute reading in modelDescription.xml / SSD files, and a counting
 * logger. Header-only (static functions), so each host is still built from one .c file.
 *
 * The hosts build for Linux x86-64 and aarch64 (gcc) and for Windows x86-64 (mingw-w64 gcc);
 * FMI_BINARIES and FMI_LIBRARY_SUFFIX name where in an unpacked FMU this platform's library is.
 */
#ifndef FMI_HOST_H
#define FMI_HOST_H

#ifdef _WIN32
#include <windows.h>
#else
#include <dlfcn.h>
#endif
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

/* ---------------------------------------------------------------------------------------- */
/* Checks                                                                                   */

static int n_passed, n_failed;

static inline void check(int ok, const char *name, const char *fmt, ...) {
    va_list args;
    printf("%s %s: ", ok ? "PASS" : "FAIL", name);
    va_start(args, fmt);
    vprintf(fmt, args);
    va_end(args);
    printf("\n");
    fflush(stdout);
    if (ok) n_passed++; else n_failed++;
}

/* ---------------------------------------------------------------------------------------- */
/* The FMU's API, loaded with dlopen / LoadLibrary                                          */

/*
 * The folder of binaries/ this host loads from and the library's file suffix. FMI 2.0 names
 * win64 and linux64; it names no folder for Linux on aarch64, where the folder of FMI 3.0
 * (aarch64-linux) is used.
 */
#ifndef FMI_BINARIES
#if defined(_WIN32)
#define FMI_BINARIES "win64"
#elif defined(__aarch64__)
#define FMI_BINARIES "aarch64-linux"
#else
#define FMI_BINARIES "linux64"
#endif
#endif
#ifdef _WIN32
#define FMI_LIBRARY_SUFFIX ".dll"
#else
#define FMI_LIBRARY_SUFFIX ".so"
#endif

typedef struct {
    void *library;
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *freeInstance;
    fmi2SetupExperimentTYPE *setupExperiment;
    fmi2EnterInitializationModeTYPE *enterInitializationMode;
    fmi2ExitInitializationModeTYPE *exitInitializationMode;
    fmi2TerminateTYPE *terminate;
    fmi2ResetTYPE *reset;
    fmi2SetRealTYPE *setReal;
    fmi2GetRealTYPE *getReal;
    fmi2GetBooleanTYPE *getBoolean;
    fmi2SetIntegerTYPE *setInteger;
    fmi2GetIntegerTYPE *getInteger;
    fmi2SetBooleanTYPE *setBoolean;
    fmi2DoStepTYPE *doStep;
    fmi2GetFMUstateTYPE *getFMUstate;
    fmi2SetFMUstateTYPE *setFMUstate;
    fmi2FreeFMUstateTYPE *freeFMUstate;
    fmi2SerializedFMUstateSizeTYPE *serializedFMUstateSize;
    fmi2SerializeFMUstateTYPE *serializeFMUstate;
    fmi2DeSerializeFMUstateTYPE *deSerializeFMUstate;
} Api;

#ifdef _WIN32
/* The address of `symbol` in `library`, or NULL (GetProcAddress returns a function pointer; it
 * travels through void * as dlsym's does). */
static inline void *library_symbol(void *library, const char *symbol) {
    FARPROC f = GetProcAddress((HMODULE)library, symbol);
    void *p;
    memcpy(&p, &f, sizeof p);
    return p;
}
static inline const char *library_error(void) {
    static char text[64];
    snprintf(text, sizeof text, "Windows error %lu", (unsigned long)GetLastError());
    return text;
}
static inline void *library_open(const char *path) { return (void *)LoadLibraryA(path); }
static inline void library_close(void *library) { FreeLibrary((HMODULE)library); }
#else
static inline void *library_symbol(void *library, const char *symbol) {
    return dlsym(library, symbol);
}
static inline const char *library_error(void) { return dlerror(); }
static inline void *library_open(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static inline void library_close(void *library) { dlclose(library); }
#endif

/* POSIX guarantees a data pointer from dlsym converts to a function pointer this way. */
#define LOAD(api, field, symbol)                                                              \
    do {                                                                                      \
        *(void **)(&(api)->field) = library_symbol((api)->library, symbol);                   \
        if (!(api)->field) {                                                                  \
            fprintf(stderr, "host: symbol %s missing: %s\n", symbol, library_error());        \
            return 0;                                                                         \
        }                                                                                     \
    } while (0)

static inline int load_api(Api *api, const char *so_path) {
    api->library = library_open(so_path);
    if (!api->library) {
        fprintf(stderr, "host: loading %s: %s\n", so_path, library_error());
        return 0;
    }
    LOAD(api, instantiate, "fmi2Instantiate");
    LOAD(api, freeInstance, "fmi2FreeInstance");
    LOAD(api, setupExperiment, "fmi2SetupExperiment");
    LOAD(api, enterInitializationMode, "fmi2EnterInitializationMode");
    LOAD(api, exitInitializationMode, "fmi2ExitInitializationMode");
    LOAD(api, terminate, "fmi2Terminate");
    LOAD(api, reset, "fmi2Reset");
    LOAD(api, setReal, "fmi2SetReal");
    LOAD(api, getReal, "fmi2GetReal");
    LOAD(api, getBoolean, "fmi2GetBoolean");
    LOAD(api, setInteger, "fmi2SetInteger");
    LOAD(api, getInteger, "fmi2GetInteger");
    LOAD(api, setBoolean, "fmi2SetBoolean");
    LOAD(api, doStep, "fmi2DoStep");
    LOAD(api, getFMUstate, "fmi2GetFMUstate");
    LOAD(api, setFMUstate, "fmi2SetFMUstate");
    LOAD(api, freeFMUstate, "fmi2FreeFMUstate");
    LOAD(api, serializedFMUstateSize, "fmi2SerializedFMUstateSize");
    LOAD(api, serializeFMUstate, "fmi2SerializeFMUstate");
    LOAD(api, deSerializeFMUstate, "fmi2DeSerializeFMUstate");
    return 1;
}

/* ---------------------------------------------------------------------------------------- */
/* modelDescription.xml: the GUID and value references by name                             */

static inline char *read_file(const char *path) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long size = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *text = malloc((size_t)size + 1);
    if (text && fread(text, 1, (size_t)size, f) != (size_t)size) {
        free(text);
        text = NULL;
    }
    if (text) text[size] = '\0';
    fclose(f);
    return text;
}

/*
 * Copies the value of attribute `attr` of the start tag beginning at `tag` into `out`. Walks
 * the tag attribute by attribute (quoted values may hold '>' or other attribute names), so
 * `name` is never matched inside e.g. a description. Returns 1 if found.
 */
static inline int tag_attribute(const char *tag, const char *attr, char *out, size_t out_size) {
    const char *p = tag + 1;
    while (*p && *p != ' ' && *p != '\t' && *p != '\n' && *p != '\r' && *p != '>') p++;
    size_t attr_len = strlen(attr);
    for (;;) {
        while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r') p++;
        if (*p == '\0' || *p == '>' || *p == '/') return 0;
        const char *key = p;
        while (*p && *p != '=' && *p != ' ' && *p != '>') p++;
        size_t key_len = (size_t)(p - key);
        while (*p == ' ') p++;
        if (*p != '=') return 0;
        p++;
        while (*p == ' ') p++;
        char quote = *p;
        if (quote != '"' && quote != '\'') return 0;
        const char *value = ++p;
        while (*p && *p != quote) p++;
        if (*p != quote) return 0;
        size_t value_len = (size_t)(p - value);
        p++;
        if (key_len == attr_len && strncmp(key, attr, attr_len) == 0) {
            if (value_len + 1 > out_size) return 0;
            memcpy(out, value, value_len);
            out[value_len] = '\0';
            return 1;
        }
    }
}

/* The value reference of the ScalarVariable called `name`, or -1. */
static inline long lookup_vr(const char *xml, const char *name) {
    char buffer[256];
    for (const char *p = strstr(xml, "<ScalarVariable"); p; p = strstr(p + 1, "<ScalarVariable")) {
        if (tag_attribute(p, "name", buffer, sizeof buffer) && strcmp(buffer, name) == 0 &&
            tag_attribute(p, "valueReference", buffer, sizeof buffer)) {
            return strtol(buffer, NULL, 10);
        }
    }
    return -1;
}

/* ---------------------------------------------------------------------------------------- */
/* Callbacks                                                                                */

typedef struct {
    int errors;           /* messages with status fmi2Error or worse */
    int illegal_sequence; /* messages that say "illegal call sequence" */
    int quiet;            /* do not print (the many-cycles test logs nothing of interest) */
} LogCounts;

static inline const char *status_name(fmi2Status s) {
    static const char *names[] = {"OK", "Warning", "Discard", "Error", "Fatal", "Pending"};
    return (s >= 0 && s <= 5) ? names[s] : "?";
}

static inline void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    char text[2048];
    va_list args;
    va_start(args, message);
    vsnprintf(text, sizeof text, message, args);
    va_end(args);
    LogCounts *counts = env;
    if (counts) {
        if (status >= fmi2Error) counts->errors++;
        if (strstr(text, "illegal call sequence")) counts->illegal_sequence++;
        if (counts->quiet) return;
    }
    fprintf(stderr, "  [%s|%s|%s] %s\n", instance ? instance : "(null)", status_name(status),
            category ? category : "(null)", text);
}

#endif
