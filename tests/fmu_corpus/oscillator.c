/*
 * A one-degree-of-freedom oscillator written against the FMI 2.0 headers the way other tools
 * export one, with the behaviours FMI 2.0 allows and real exports show, chosen per FMU by the
 * generated profile.h (tests/fmu_corpus/build_corpus.py):
 *
 *     m x'' + d x' + k (x - x_rest) = f                 x, f along the FMU's own axis
 *
 *   INTEGRATOR_EULER   explicit (forward) Euler, SUBSTEPS equal steps per doStep (OpenModelica's
 *                      co-simulation export takes one); otherwise classical RK4 on SUBSTEPS steps
 *   STRICT_TIME        doStep must start exactly at the FMU's time (no tolerance)
 *   STRICT_STOP        a doStep ending past the stopTime given to fmi2SetupExperiment, by any
 *                      amount, is refused with fmi2Error (FMI 2.0 allows it)
 *   CALL_TRACE         every FMI call is logged in category logFmi2Call when that category is on
 *   CHATTY             a message of status OK every doStep whatever the logging settings
 *   STATE_LIE          declares canGetAndSetFMUstate="false" but answers fmi2GetFMUstate with OK;
 *                      the next doStep then fails
 *   INTERFACE_ME       Model Exchange only: the state derivatives, no doStep
 *
 * The force is held over each step (the FMI default; canInterpolateInputs is false). Every FMU
 * computes its energies, kinetic m v^2 / 2, potential k (x - x_rest)^2 / 2 and dissipated (the
 * integral of d v^2, integrated with the motion); those its model description declares are outputs.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "profile.h"

enum { FORCE, POSITION, VELOCITY, ACCELERATION, MASS, STIFFNESS, DAMPING, REST, KINETIC, POTENTIAL, DISSIPATED,
       N_VARS };

typedef struct {
    fmi2CallbackFunctions cb;
    char name[256];
    int logging_on, trace_on, error_on;
    double r[N_VARS];
    double time, stop_time;
    int stop_defined, initialized, state_given_away;
} Instance;

#define CALL(inst, ...) do { if ((inst)->trace_on) (inst)->cb.logger((inst)->cb.componentEnvironment, (inst)->name, \
                                 fmi2OK, "logFmi2Call", __VA_ARGS__); } while (0)
#define ERROR(inst, ...) do { if ((inst)->error_on) (inst)->cb.logger((inst)->cb.componentEnvironment, (inst)->name, \
                                  fmi2Error, "logStatusError", __VA_ARGS__); } while (0)

static double accel(const Instance *s, double x, double v) {
    const double *r = s->r;
    return (r[FORCE] - r[DAMPING] * v - r[STIFFNESS] * (x - r[REST])) / r[MASS];
}

static void update_energies(Instance *s) {
    double *r = s->r, dx = r[POSITION] - r[REST];
    r[KINETIC] = 0.5 * r[MASS] * r[VELOCITY] * r[VELOCITY];
    r[POTENTIAL] = 0.5 * r[STIFFNESS] * dx * dx;
}

static int is_output(fmi2ValueReference vr) {
    return vr == POSITION || vr == VELOCITY || vr == ACCELERATION || vr == KINETIC || vr == POTENTIAL
           || vr == DISSIPATED;
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String categories[]) {
    Instance *s = (Instance *)c;
    s->logging_on = on;
    s->trace_on = on && n == 0;
    s->error_on = 1;  /* errors are always reported unless categories exclude them */
    if (on && n > 0) {
        s->error_on = 0;
        for (size_t i = 0; i < n; i++) {
            if (strcmp(categories[i], "logFmi2Call") == 0 || strcmp(categories[i], "logAll") == 0) s->trace_on = 1;
            if (strcmp(categories[i], "logStatusError") == 0 || strcmp(categories[i], "logAll") == 0) s->error_on = 1;
        }
    }
    CALL(s, "fmi2SetDebugLogging(loggingOn=%d, nCategories=%zu)", (int)on, n);
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean loggingOn) {
    (void)resources; (void)visible;
    Instance *s = calloc(1, sizeof *s);
    if (s == NULL) return NULL;
    s->cb = *cb;
    snprintf(s->name, sizeof s->name, "%s", name);
    s->logging_on = s->trace_on = loggingOn;
    s->error_on = 1;
    if (type != (INTERFACE_ME ? fmi2ModelExchange : fmi2CoSimulation) || strcmp(guid, MODEL_GUID) != 0) {
        ERROR(s, "fmi2Instantiate: wrong fmuType %d or GUID %s", (int)type, guid);
        free(s);
        return NULL;
    }
    for (int i = 0; i < N_VARS; i++) s->r[i] = STARTS[i];
    CALL(s, "fmi2Instantiate(instanceName=%s, fmuType=%d, loggingOn=%d)", name, (int)type, (int)loggingOn);
    return s;
}

void fmi2FreeInstance(fmi2Component c) { free(c); }

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDefined, fmi2Real tol, fmi2Real start,
                               fmi2Boolean stopDefined, fmi2Real stop) {
    Instance *s = (Instance *)c;
    CALL(s, "fmi2SetupExperiment(toleranceDefined=%d, tolerance=%.17g, startTime=%.17g, stopTimeDefined=%d, "
            "stopTime=%.17g)", (int)tolDefined, tol, start, (int)stopDefined, stop);
    s->time = start;
    s->stop_defined = stopDefined;
    s->stop_time = stop;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    CALL((Instance *)c, "fmi2EnterInitializationMode()");
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Instance *s = (Instance *)c;
    CALL(s, "fmi2ExitInitializationMode()");
    if (!(s->r[MASS] > 0.0)) {
        ERROR(s, "%s must be > 0 (got %g)", NAMES[MASS], s->r[MASS]);
        return fmi2Error;
    }
    s->r[POSITION] = s->r[REST];
    s->r[VELOCITY] = 0.0;
    s->r[ACCELERATION] = accel(s, s->r[POSITION], 0.0);
    s->r[DISSIPATED] = 0.0;
    update_energies(s);
    s->initialized = 1;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) { CALL((Instance *)c, "fmi2Terminate()"); return fmi2OK; }
fmi2Status fmi2Reset(fmi2Component c) { CALL((Instance *)c, "fmi2Reset()"); return fmi2OK; }

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real value[]) {
    Instance *s = (Instance *)c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= N_VARS) { ERROR(s, "fmi2GetReal: unknown valueReference %u", vr[i]); return fmi2Error; }
        value[i] = s->r[vr[i]];
        CALL(s, "fmi2GetReal: #r%u# = %.17g", vr[i], value[i]);
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real value[]) {
    Instance *s = (Instance *)c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= N_VARS || is_output(vr[i])) {
            ERROR(s, "fmi2SetReal: valueReference %u cannot be set", vr[i]);
            return fmi2Error;
        }
        CALL(s, "fmi2SetReal: #r%u# = %.17g", vr[i], value[i]);
        s->r[vr[i]] = value[i];
    }
    return fmi2OK;
}

#define NONE(function, type, constness)                                                              \
    fmi2Status function(fmi2Component c, const fmi2ValueReference vr[], size_t n, constness type v[]) { \
        (void)vr; (void)v;                                                                           \
        if (n) { ERROR((Instance *)c, #function ": this FMU has no such variables"); return fmi2Error; } \
        return fmi2OK;                                                                               \
    }
NONE(fmi2GetInteger, fmi2Integer, )
NONE(fmi2GetBoolean, fmi2Boolean, )
NONE(fmi2GetString, fmi2String, )
NONE(fmi2SetInteger, fmi2Integer, const)
NONE(fmi2SetBoolean, fmi2Boolean, const)
NONE(fmi2SetString, fmi2String, const)

static fmi2Status unsupported(fmi2Component c, const char *what) {
    ERROR((Instance *)c, "%s is not supported", what);
    return fmi2Error;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) {
#if STATE_LIE
    Instance *s = (Instance *)c;
    CALL(s, "fmi2GetFMUstate()");
    *state = (fmi2FMUstate)s;  /* nothing is saved */
    s->state_given_away = 1;
    return fmi2OK;
#else
    (void)state;
    return unsupported(c, "fmi2GetFMUstate");
#endif
}
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
#if STATE_LIE
    (void)state;
    CALL((Instance *)c, "fmi2SetFMUstate()");
    return fmi2OK;
#else
    (void)state;
    return unsupported(c, "fmi2SetFMUstate");
#endif
}
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) {
#if STATE_LIE
    CALL((Instance *)c, "fmi2FreeFMUstate()");
    *state = NULL;
    return fmi2OK;
#else
    (void)state;
    return unsupported(c, "fmi2FreeFMUstate");
#endif
}
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) {
    (void)s; (void)n; return unsupported(c, "fmi2SerializedFMUstateSize");
}
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) {
    (void)s; (void)b; (void)n; return unsupported(c, "fmi2SerializeFMUstate");
}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) {
    (void)s; (void)b; (void)n; return unsupported(c, "fmi2DeSerializeFMUstate");
}
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference k[], size_t nk, const fmi2Real dk[], fmi2Real du[]) {
    (void)u; (void)nu; (void)k; (void)nk; (void)dk; (void)du; return unsupported(c, "fmi2GetDirectionalDerivative");
}

#if INTERFACE_ME
/* Model Exchange: the importer integrates x' = v, v' = a itself */
fmi2Status fmi2EnterEventMode(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) {
    (void)c;
    memset(info, 0, sizeof *info);
    return fmi2OK;
}
fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSet, fmi2Boolean *enterEvent,
                                       fmi2Boolean *terminate) {
    (void)c; (void)noSet;
    *enterEvent = fmi2False;
    *terminate = fmi2False;
    return fmi2OK;
}
fmi2Status fmi2SetTime(fmi2Component c, fmi2Real t) { ((Instance *)c)->time = t; return fmi2OK; }
fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t n) {
    Instance *s = (Instance *)c;
    if (n != 2) return unsupported(c, "fmi2SetContinuousStates with n != 2");
    s->r[POSITION] = x[0];
    s->r[VELOCITY] = x[1];
    s->r[ACCELERATION] = accel(s, x[0], x[1]);
    return fmi2OK;
}
fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t n) {
    Instance *s = (Instance *)c;
    if (n != 2) return unsupported(c, "fmi2GetDerivatives with n != 2");
    dx[0] = s->r[VELOCITY];
    dx[1] = accel(s, s->r[POSITION], s->r[VELOCITY]);
    return fmi2OK;
}
fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real z[], size_t n) { (void)c; (void)z; (void)n; return fmi2OK; }
fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t n) {
    Instance *s = (Instance *)c;
    if (n != 2) return unsupported(c, "fmi2GetContinuousStates with n != 2");
    x[0] = s->r[POSITION];
    x[1] = s->r[VELOCITY];
    return fmi2OK;
}
fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x[], size_t n) {
    (void)c;
    for (size_t i = 0; i < n; i++) x[i] = 1.0;
    return fmi2OK;
}
#else
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    (void)vr; (void)n; (void)order; (void)value; return unsupported(c, "fmi2SetRealInputDerivatives");
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                        const fmi2Integer order[], fmi2Real value[]) {
    (void)vr; (void)n; (void)order; (void)value; return unsupported(c, "fmi2GetRealOutputDerivatives");
}

/* x' = v, v' = a, and the dissipated energy D' = d v^2 with the same integrator */
static void integrate(Instance *s, double h) {
    double *r = s->r, x = r[POSITION], v = r[VELOCITY], e = r[DISSIPATED], d = r[DAMPING], dt = h / SUBSTEPS;
    for (int i = 0; i < SUBSTEPS; i++) {
#if INTEGRATOR_EULER
        double a = accel(s, x, v);
        e += dt * d * v * v;
        x += dt * v;
        v += dt * a;
#else
        double a1 = accel(s, x, v);
        double x2 = x + 0.5 * dt * v, v2 = v + 0.5 * dt * a1, a2 = accel(s, x2, v2);
        double x3 = x + 0.5 * dt * v2, v3 = v + 0.5 * dt * a2, a3 = accel(s, x3, v3);
        double x4 = x + dt * v3, v4 = v + dt * a3, a4 = accel(s, x4, v4);
        e += dt / 6.0 * d * (v * v + 2.0 * v2 * v2 + 2.0 * v3 * v3 + v4 * v4);
        x += dt / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + v4);
        v += dt / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
#endif
    }
    r[POSITION] = x;
    r[VELOCITY] = v;
    r[ACCELERATION] = accel(s, x, v);
    r[DISSIPATED] = e;
    update_energies(s);
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetPrior) {
    Instance *s = (Instance *)c;
    CALL(s, "fmi2DoStep(currentCommunicationPoint=%.17g, communicationStepSize=%.17g, "
            "noSetFMUStatePriorToCurrentPoint=%d)", t, h, (int)noSetPrior);
    if (s->state_given_away) {
        ERROR(s, "fmi2DoStep: internal solver state lost after fmi2GetFMUstate");
        return fmi2Error;
    }
#if STRICT_TIME
    if (t != s->time) {
        ERROR(s, "fmi2DoStep: currentCommunicationPoint %.17g is not the FMU's time %.17g", t, s->time);
        return fmi2Error;
    }
#endif
#if STRICT_STOP
    if (s->stop_defined && t + h > s->stop_time) {
        ERROR(s, "fmi2DoStep: the step to %.17g ends after stopTime %.17g", t + h, s->stop_time);
        return fmi2Error;
    }
#endif
    integrate(s, h);
    s->time = t + h;
#if CHATTY
    s->cb.logger(s->cb.componentEnvironment, s->name, fmi2OK, "logEvents", "step to t = %.17g: %s = %.17g",
                 s->time, NAMES[POSITION], s->r[POSITION]);
#endif
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c) { return unsupported(c, "fmi2CancelStep"); }
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind k, fmi2Status *v) {
    (void)k; (void)v; return unsupported(c, "fmi2GetStatus");
}
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real *v) {
    if (k != fmi2LastSuccessfulTime) return unsupported(c, "fmi2GetRealStatus");
    *v = ((Instance *)c)->time;
    return fmi2OK;
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind k, fmi2Integer *v) {
    (void)k; (void)v; return unsupported(c, "fmi2GetIntegerStatus");
}
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean *v) {
    if (k != fmi2Terminated) return unsupported(c, "fmi2GetBooleanStatus");
    *v = fmi2False;
    return fmi2OK;
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind k, fmi2String *v) {
    (void)k; (void)v; return unsupported(c, "fmi2GetStringStatus");
}
#endif
