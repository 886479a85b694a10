/*
 * FMI 2.0 co-simulation front for a pythonfmu 0.7 FMU.
 *
 * The FMU's binary (binaries/<platform>/<modelIdentifier>.so) is this file; pythonfmu's own
 * library is shipped as resources/pythonfmu-export.so and every call is forwarded to it.  The
 * shim exists to give the Python adapters proper fmi2 semantics where pythonfmu 0.7 has none:
 *
 * 1. fmi2Error.  pythonfmu 0.7 turns a Python exception into fmi2Fatal and, worse, releases the
 *    Python instance's references on that path and again when the instance is freed (a double
 *    decref that later crashes the process).  So the adapters never let an exception reach
 *    pythonfmu: they log the reason (fmi2Error for a refused parameter or input, fmi2Fatal for
 *    anything unexpected) and return normally.  The shim returns, for every call, the worst of
 *    pythonfmu's status and the worst status logged during that call.
 * 2. Logging.  pythonfmu drops every message, errors included, while debug logging is off.  The
 *    shim keeps the inner instance's logging on and filters itself: messages with status
 *    fmi2Warning or worse always reach the master; the others only when the master enabled
 *    debug logging (for all categories, or for the categories it named).
 * 3. State memory.  fmi2GetFMUstate into an existing state makes pythonfmu overwrite the pointer
 *    without releasing the old Python object (a leak); the shim frees the old state first.
 * 4. Fatal errors.  When a Python exception does reach pythonfmu (one raised outside the
 *    adapters' guard, e.g. inside pythonfmu's own get_real, or a BaseException the adapter did not
 *    catch), pythonfmu's handle_py_exception releases its references to the Python instance, its
 *    class and its log queue, and returns fmi2Fatal, but keeps the dangling pointers: any later
 *    call uses freed objects, and fmi2FreeInstance (~PySlaveInstance -> cleanPyObject) releases
 *    all three a second time.  The log queue is still referenced by the instance, so that second
 *    release frees a list the instance points to; the garbage collector later walks it, or the
 *    heap is corrupted (a segfault at interpreter exit, "free(): corrupted unsorted chunks").
 *    So once pythonfmu itself returns fmi2Fatal the shim stops forwarding: every later call
 *    answers fmi2Fatal without reaching pythonfmu, and fmi2FreeInstance frees only the shim's own
 *    memory and keeps the inner library loaded, as FMI 2.0 requires of an instance after
 *    fmi2Fatal (no further calls).  The C++ object is leaked (a few hundred bytes), never
 *    destroyed.
 * 5. Teardown at exit.  pythonfmu keeps the interpreter helper in a static std::shared_ptr and
 *    also resets it from a library destructor (finalizePythonInterpreter).  Its library is never
 *    unloaded (it defines STB_GNU_UNIQUE symbols, from std::regex, so glibc marks it NODELETE),
 *    so at process exit the C++ runtime first destroys the shared_ptr (atexit order), and then the
 *    library destructor assigns to the destroyed object: it reads and releases the freed control
 *    block (valgrind: "Invalid read of size 4 in finalizePythonInterpreter", the block freed by
 *    __run_exit_handlers).  Most exits survive it; now and then the heap is corrupted ("free():
 *    corrupted unsorted chunks" after a run had finished).  So when the last instance of this
 *    library is freed in a process whose interpreter pythonfmu did not start, the shim calls
 *    finalizePythonInterpreter itself, while everything is intact: the pointer is then empty when
 *    both exit paths run, and each does nothing.  (When pythonfmu started the interpreter, a C
 *    host, resetting it would finalise Python, so the shim leaves that case as it is.)
 *
 * Messages from the inner library are formatted here (vsnprintf) and passed on as ("%s", text).
 */
#define _GNU_SOURCE /* RTLD_DEFAULT */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#define INNER_LIBRARY "pythonfmu-export.so"
#define MESSAGE_CAPACITY 8192

typedef struct {
    void *handle;
    fmi2InstantiateTYPE *Instantiate;
    fmi2FreeInstanceTYPE *FreeInstance;
    fmi2SetupExperimentTYPE *SetupExperiment;
    fmi2EnterInitializationModeTYPE *EnterInitializationMode;
    fmi2ExitInitializationModeTYPE *ExitInitializationMode;
    fmi2TerminateTYPE *Terminate;
    fmi2ResetTYPE *Reset;
    fmi2GetRealTYPE *GetReal;
    fmi2GetIntegerTYPE *GetInteger;
    fmi2GetBooleanTYPE *GetBoolean;
    fmi2GetStringTYPE *GetString;
    fmi2SetRealTYPE *SetReal;
    fmi2SetIntegerTYPE *SetInteger;
    fmi2SetBooleanTYPE *SetBoolean;
    fmi2SetStringTYPE *SetString;
    fmi2GetFMUstateTYPE *GetFMUstate;
    fmi2SetFMUstateTYPE *SetFMUstate;
    fmi2FreeFMUstateTYPE *FreeFMUstate;
    fmi2SerializedFMUstateSizeTYPE *SerializedFMUstateSize;
    fmi2SerializeFMUstateTYPE *SerializeFMUstate;
    fmi2DeSerializeFMUstateTYPE *DeSerializeFMUstate;
    fmi2GetDirectionalDerivativeTYPE *GetDirectionalDerivative;
    fmi2SetRealInputDerivativesTYPE *SetRealInputDerivatives;
    fmi2GetRealOutputDerivativesTYPE *GetRealOutputDerivatives;
    fmi2DoStepTYPE *DoStep;
    fmi2CancelStepTYPE *CancelStep;
    fmi2GetStatusTYPE *GetStatus;
    fmi2GetRealStatusTYPE *GetRealStatus;
    fmi2GetIntegerStatusTYPE *GetIntegerStatus;
    fmi2GetBooleanStatusTYPE *GetBooleanStatus;
    fmi2GetStringStatusTYPE *GetStringStatus;
    void (*finalize)(void); /* pythonfmu's finalizePythonInterpreter, if it exports one */
} InnerLibrary;

/* instances of this library copy whose C++ object is alive, and whether the host runs Python */
static long live_inner_instances = 0;
static int python_hosted = -1;

static int host_runs_python(void) {
    int (*is_initialized)(void);
    *(void **)(&is_initialized) = dlsym(RTLD_DEFAULT, "Py_IsInitialized");
    return is_initialized != NULL && is_initialized();
}

typedef struct {
    InnerLibrary lib;
    fmi2Component inner;
    fmi2CallbackFunctions outer;    /* the master's callbacks */
    fmi2CallbackFunctions to_inner; /* ours, handed to pythonfmu */
    char *instance_name;
    int debug_logging;
    size_t n_categories;
    char **categories;
    fmi2Status worst_logged; /* worst status of the messages logged during the current call */
    int inner_released;      /* pythonfmu returned fmi2Fatal: its Python references are gone */
} Shim;

static int category_enabled(const Shim *s, fmi2String category) {
    if (!s->debug_logging) return 0;
    if (s->n_categories == 0) return 1;
    for (size_t i = 0; i < s->n_categories; i++) {
        if (strcmp(s->categories[i], "logAll") == 0) return 1;
        if (category != NULL && strcmp(s->categories[i], category) == 0) return 1;
    }
    return 0;
}

static void shim_log(Shim *s, fmi2Status status, fmi2String category, const char *text) {
    if (s->outer.logger == NULL) return;
    if (status < fmi2Warning && !category_enabled(s, category)) return;
    s->outer.logger(s->outer.componentEnvironment, s->instance_name, status,
                    category != NULL ? category : "logAll", "%s", text);
}

static void inner_logger(fmi2ComponentEnvironment env, fmi2String instance_name, fmi2Status status,
                         fmi2String category, fmi2String message, ...) {
    Shim *s = (Shim *)env;
    char text[MESSAGE_CAPACITY];
    va_list args;
    (void)instance_name;
    va_start(args, message);
    vsnprintf(text, sizeof text, message != NULL ? message : "", args);
    va_end(args);
    if (status >= fmi2Error && status > s->worst_logged) s->worst_logged = status;
    shim_log(s, status, category, text);
}

/* A call fails as badly as the worst error the adapter logged while serving it. */
static fmi2Status settle(Shim *s, fmi2Status status) {
    if (status == fmi2Fatal) s->inner_released = 1; /* pythonfmu's own exception path (point 4 above) */
    if (s->worst_logged > status) status = s->worst_logged;
    s->worst_logged = fmi2OK;
    return status;
}

static char *resource_path(fmi2String location) {
    const char *p = location;
    if (strncmp(p, "file://", 7) == 0) {
        p += 7;
        if (strncmp(p, "localhost/", 10) == 0) p += 9;
    } else if (strncmp(p, "file:", 5) == 0) {
        p += 5;
    }
    char *path = malloc(strlen(p) + 1);
    if (path == NULL) return NULL;
    char *out = path;
    for (; *p; p++) {
        if (p[0] == '%' && p[1] && p[2]) {
            char hex[3] = {p[1], p[2], 0};
            *out++ = (char)strtol(hex, NULL, 16);
            p += 2;
        } else {
            *out++ = *p;
        }
    }
    *out = 0;
    size_t n = strlen(path);
    while (n > 1 && path[n - 1] == '/') path[--n] = 0;
    return path;
}

static int load_inner(InnerLibrary *lib, const char *resources, char *why, size_t why_size) {
    size_t n = strlen(resources) + strlen(INNER_LIBRARY) + 2;
    char *file = malloc(n);
    if (file == NULL) return snprintf(why, why_size, "out of memory"), 0;
    snprintf(file, n, "%s/%s", resources, INNER_LIBRARY);
    /* lazy: the Python C-API symbols are resolved from the hosting interpreter */
    lib->handle = dlopen(file, RTLD_LAZY | RTLD_LOCAL);
    free(file);
    if (lib->handle == NULL) return snprintf(why, why_size, "cannot load %s: %s", INNER_LIBRARY, dlerror()), 0;
#define BIND(name)                                                                      \
    do {                                                                                \
        *(void **)(&lib->name) = dlsym(lib->handle, "fmi2" #name);                      \
        if (lib->name == NULL) {                                                        \
            snprintf(why, why_size, "%s lacks fmi2" #name, INNER_LIBRARY);              \
            dlclose(lib->handle);                                                       \
            return 0;                                                                   \
        }                                                                               \
    } while (0)
    BIND(Instantiate); BIND(FreeInstance); BIND(SetupExperiment);
    BIND(EnterInitializationMode); BIND(ExitInitializationMode); BIND(Terminate); BIND(Reset);
    BIND(GetReal); BIND(GetInteger); BIND(GetBoolean); BIND(GetString);
    BIND(SetReal); BIND(SetInteger); BIND(SetBoolean); BIND(SetString);
    BIND(GetFMUstate); BIND(SetFMUstate); BIND(FreeFMUstate);
    BIND(SerializedFMUstateSize); BIND(SerializeFMUstate); BIND(DeSerializeFMUstate);
    BIND(GetDirectionalDerivative); BIND(SetRealInputDerivatives); BIND(GetRealOutputDerivatives);
    BIND(DoStep); BIND(CancelStep);
    BIND(GetStatus); BIND(GetRealStatus); BIND(GetIntegerStatus); BIND(GetBooleanStatus);
    BIND(GetStringStatus);
#undef BIND
    *(void **)(&lib->finalize) = dlsym(lib->handle, "finalizePythonInterpreter");
    return 1;
}

static void free_categories(Shim *s) {
    for (size_t i = 0; i < s->n_categories; i++) free(s->categories[i]);
    free(s->categories);
    s->categories = NULL;
    s->n_categories = 0;
}

static void destroy(Shim *s) {
    if (s->lib.handle != NULL) dlclose(s->lib.handle);
    free_categories(s);
    free(s->instance_name);
    free(s);
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    Shim *s = calloc(1, sizeof *s);
    if (s == NULL || functions == NULL || instanceName == NULL) {
        free(s);
        return NULL;
    }
    s->outer = *functions;
    s->instance_name = strdup(instanceName);
    if (s->instance_name == NULL) {
        free(s);
        return NULL;
    }
    s->debug_logging = loggingOn == fmi2True;
    s->to_inner = *functions;
    s->to_inner.logger = inner_logger;
    s->to_inner.componentEnvironment = s;
    if (fmuType != fmi2CoSimulation) {
        shim_log(s, fmi2Error, "logStatusError", "fmi2Instantiate: this FMU supports co-simulation only");
        destroy(s);
        return NULL;
    }
    if (fmuResourceLocation == NULL) {
        shim_log(s, fmi2Error, "logStatusError", "fmi2Instantiate: fmuResourceLocation is NULL");
        destroy(s);
        return NULL;
    }
    char why[1024];
    char *resources = resource_path(fmuResourceLocation);
    int loaded = resources != NULL && load_inner(&s->lib, resources, why, sizeof why);
    free(resources);
    if (!loaded) {
        shim_log(s, fmi2Error, "logStatusError", why);
        s->lib.handle = NULL;
        destroy(s);
        return NULL;
    }
    if (python_hosted < 0) python_hosted = host_runs_python(); /* before pythonfmu may start one */
    s->inner = s->lib.Instantiate(instanceName, fmuType, fmuGUID, fmuResourceLocation, &s->to_inner,
                                  visible, fmi2True);
    if (s->inner == NULL) {
        destroy(s);
        return NULL;
    }
    __atomic_add_fetch(&live_inner_instances, 1, __ATOMIC_SEQ_CST);
    s->worst_logged = fmi2OK;
    return s;
}

void fmi2FreeInstance(fmi2Component c) {
    Shim *s = (Shim *)c;
    if (s == NULL) return;
    if (s->inner_released) {
        /* destroying the C++ instance would release its Python references a second time */
        s->lib.handle = NULL; /* keep the inner library (and the leaked instance's code) loaded */
    } else {
        s->lib.FreeInstance(s->inner);
        /* the last one: drop pythonfmu's interpreter helper now, not in its broken exit path (5.) */
        if (__atomic_sub_fetch(&live_inner_instances, 1, __ATOMIC_SEQ_CST) == 0 && python_hosted == 1
            && s->lib.finalize != NULL)
            s->lib.finalize();
    }
    destroy(s);
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    Shim *s = (Shim *)c;
    if (s == NULL) return fmi2Error;
    free_categories(s);
    s->debug_logging = loggingOn == fmi2True;
    if (nCategories > 0 && categories != NULL) {
        s->categories = calloc(nCategories, sizeof *s->categories);
        if (s->categories == NULL) return fmi2Error;
        s->n_categories = nCategories;
        for (size_t i = 0; i < nCategories; i++) {
            s->categories[i] = strdup(categories[i] != NULL ? categories[i] : "");
            if (s->categories[i] == NULL) {
                free_categories(s);
                return fmi2Error;
            }
        }
    }
    return fmi2OK;
}

static fmi2Status refuse_released(Shim *s) {
    shim_log(s, fmi2Fatal, "logStatusFatal",
             "the FMU's Python instance was released after an earlier fmi2Fatal: no further calls are possible");
    return fmi2Fatal;
}

#define SHIM_OR_ERROR                                      \
    Shim *s = (Shim *)c;                                   \
    if (s == NULL) return fmi2Error;                       \
    if (s->inner_released) return refuse_released(s);      \
    s->worst_logged = fmi2OK

#define FORWARD(name, ...)                \
    SHIM_OR_ERROR;                        \
    return settle(s, s->lib.name(s->inner, __VA_ARGS__))

#define FORWARD0(name)                    \
    SHIM_OR_ERROR;                        \
    return settle(s, s->lib.name(s->inner))

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    FORWARD(SetupExperiment, toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime);
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) { FORWARD0(EnterInitializationMode); }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { FORWARD0(ExitInitializationMode); }
fmi2Status fmi2Terminate(fmi2Component c) { FORWARD0(Terminate); }
fmi2Status fmi2Reset(fmi2Component c) { FORWARD0(Reset); }

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    FORWARD(GetReal, vr, nvr, value);
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    FORWARD(GetInteger, vr, nvr, value);
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    FORWARD(GetBoolean, vr, nvr, value);
}
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    FORWARD(GetString, vr, nvr, value);
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    FORWARD(SetReal, vr, nvr, value);
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    FORWARD(SetInteger, vr, nvr, value);
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    FORWARD(SetBoolean, vr, nvr, value);
}
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    FORWARD(SetString, vr, nvr, value);
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    SHIM_OR_ERROR;
    if (FMUstate == NULL) return fmi2Error;
    if (*FMUstate != NULL) {
        /* "store into the existing state": release the old one, pythonfmu would leak it */
        fmi2Status freed = settle(s, s->lib.FreeFMUstate(s->inner, FMUstate));
        if (freed > fmi2Warning) return freed;
        *FMUstate = NULL;
    }
    return settle(s, s->lib.GetFMUstate(s->inner, FMUstate));
}
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) { FORWARD(SetFMUstate, FMUstate); }
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    SHIM_OR_ERROR;
    if (FMUstate == NULL || *FMUstate == NULL) return fmi2OK;
    fmi2Status status = settle(s, s->lib.FreeFMUstate(s->inner, FMUstate));
    *FMUstate = NULL;
    return status;
}
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) {
    FORWARD(SerializedFMUstateSize, FMUstate, size);
}
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size) {
    FORWARD(SerializeFMUstate, FMUstate, serializedState, size);
}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate) {
    FORWARD(DeSerializeFMUstate, serializedState, size, FMUstate);
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    FORWARD(GetDirectionalDerivative, vUnknown_ref, nUnknown, vKnown_ref, nKnown, dvKnown, dvUnknown);
}
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    FORWARD(SetRealInputDerivatives, vr, nvr, order, value);
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    FORWARD(GetRealOutputDerivatives, vr, nvr, order, value);
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    FORWARD(DoStep, currentCommunicationPoint, communicationStepSize, noSetFMUStatePriorToCurrentPoint);
}
fmi2Status fmi2CancelStep(fmi2Component c) { FORWARD0(CancelStep); }

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Status *value) {
    FORWARD(GetStatus, kind, value);
}
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Real *value) {
    FORWARD(GetRealStatus, kind, value);
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Integer *value) {
    FORWARD(GetIntegerStatus, kind, value);
}
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Boolean *value) {
    FORWARD(GetBooleanStatus, kind, value);
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind kind, fmi2String *value) {
    FORWARD(GetStringStatus, kind, value);
}
