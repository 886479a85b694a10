/*
 * c_structure's FMI 2.0 co-simulation layer over the model of model.h, written directly against
 * the FMI 2.0 headers, the way a Modelica tool or an FMU SDK exports one.  In this project it
 * stands for a structure FMU exported by another tool: its own variable names (F, s, v, a, m, d,
 * k, k3, s0, v0, h_max), no state saving, its own integrator.
 *
 * canInterpolateInputs: fmi2SetRealInputDerivatives (order 1) ramps F over the coming step,
 * F(t) = F(tc) + dF (t - tc); fmi2SetReal on F without a derivative holds it.
 * maxOutputDerivativeOrder 1: fmi2GetRealOutputDerivatives gives ds/dt, dv/dt, da/dt.
 */
#include "fmi2Functions.h"
#include "model.h"

typedef struct {
    fmi2CallbackFunctions callbacks;
} Layer2;

static void log_fmi2(Model *m, int status, const char *category, const char *text) {
    const fmi2CallbackFunctions *cb = &((Layer2 *)m->layer)->callbacks;
    if (cb->logger != NULL) cb->logger(cb->componentEnvironment, m->instance_name, (fmi2Status)status, category, "%s", text);
}

static double ramped_force(Model *m, double t) {
    return m->slope == 0.0 ? m->r[VR_F] : m->r[VR_F] + m->slope * (t - m->step_start);
}

#define MODEL_OR_ERROR            \
    Model *m = (Model *)c;        \
    if (m == NULL) return fmi2Error

#define REQUIRE_PHASE(condition, function)                                                             \
    if (!(condition)) {                                                                                \
        LOG_ERROR(m, "%s is not allowed in the current state (phase %d)", function, (int)m->phase);     \
        return fmi2Error;                                                                              \
    }

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    (void)nCategories;
    (void)categories;
    MODEL_OR_ERROR;
    m->debug_logging = loggingOn == fmi2True;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    (void)fmuResourceLocation;
    (void)visible;
    if (functions == NULL || instanceName == NULL) return NULL;
    Model *m = model_new(instanceName);
    Layer2 *layer = calloc(1, sizeof *layer);
    if (m == NULL || layer == NULL) {
        model_free(m);
        free(layer);
        return NULL;
    }
    layer->callbacks = *functions;
    m->layer = layer;
    m->log = log_fmi2;
    m->force_at = ramped_force;
    m->debug_logging = loggingOn == fmi2True;
    if (fmuType != fmi2CoSimulation) {
        LOG_ERROR(m, "fmi2Instantiate: fmuType = %d is not supported: c_structure is a co-simulation FMU", (int)fmuType);
        model_free(m);
        return NULL;
    }
    if (fmuGUID == NULL || strcmp(fmuGUID, MODEL_GUID) != 0) {
        LOG_ERROR(m, "fmi2Instantiate: fmuGUID = %s does not match this binary's GUID %s",
                  fmuGUID == NULL ? "(null)" : fmuGUID, MODEL_GUID);
        model_free(m);
        return NULL;
    }
    model_reset(m);
    return m;
}

void fmi2FreeInstance(fmi2Component c) { model_free((Model *)c); }

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    (void)toleranceDefined;
    (void)tolerance;
    MODEL_OR_ERROR;
    REQUIRE_PHASE(m->phase == INSTANTIATED, "fmi2SetupExperiment");
    if (!isfinite(startTime) || (stopTimeDefined == fmi2True && !(stopTime >= startTime))) {
        LOG_ERROR(m, "fmi2SetupExperiment: startTime = %.17g, stopTime = %.17g: need a finite start time "
                  "and stopTime >= startTime", startTime, stopTime);
        return (fmi2Status)model_fail(m, STATUS_ERROR);
    }
    m->start_time = m->time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    MODEL_OR_ERROR;
    REQUIRE_PHASE(m->phase == INSTANTIATED, "fmi2EnterInitializationMode");
    m->phase = INITIALIZATION_MODE;
    model_initial_outputs(m);
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    MODEL_OR_ERROR;
    REQUIRE_PHASE(m->phase == INITIALIZATION_MODE, "fmi2ExitInitializationMode");
    return (fmi2Status)model_exit_initialization(m, "fmi2ExitInitializationMode");
}

fmi2Status fmi2Terminate(fmi2Component c) {
    MODEL_OR_ERROR;
    REQUIRE_PHASE(m->phase == STEP_MODE, "fmi2Terminate");
    m->phase = TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    MODEL_OR_ERROR;
    model_reset(m);
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    MODEL_OR_ERROR;
    if (check_references(m, vr, nvr, N_REALS, "fmi2GetReal") != STATUS_OK) return fmi2Error;
    for (size_t i = 0; i < nvr; i++) value[i] = m->r[vr[i]];
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    MODEL_OR_ERROR;
    return (fmi2Status)model_set_reals(m, vr, nvr, value, "fmi2SetReal");
}

/* c_structure has only Real variables */
#define NO_VARIABLES_OF_TYPE(function, type, constness)                                               \
    fmi2Status function(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, constness type value[]) { \
        (void)value;                                                                                  \
        MODEL_OR_ERROR;                                                                               \
        return (fmi2Status)check_references(m, vr, nvr, 0, #function);                                \
    }
NO_VARIABLES_OF_TYPE(fmi2GetInteger, fmi2Integer, )
NO_VARIABLES_OF_TYPE(fmi2GetBoolean, fmi2Boolean, )
NO_VARIABLES_OF_TYPE(fmi2GetString, fmi2String, )
NO_VARIABLES_OF_TYPE(fmi2SetInteger, fmi2Integer, const)
NO_VARIABLES_OF_TYPE(fmi2SetBoolean, fmi2Boolean, const)
NO_VARIABLES_OF_TYPE(fmi2SetString, fmi2String, const)

static fmi2Status not_supported(fmi2Component c, const char *function, const char *why) {
    MODEL_OR_ERROR;
    LOG_ERROR(m, "%s is not supported: %s", function, why);
    return fmi2Error;
}

#define NO_STATE "canGetAndSetFMUstate is false"
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; return not_supported(c, "fmi2GetFMUstate", NO_STATE); }
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { (void)s; return not_supported(c, "fmi2SetFMUstate", NO_STATE); }
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; return not_supported(c, "fmi2FreeFMUstate", NO_STATE); }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) {
    (void)s; (void)n;
    return not_supported(c, "fmi2SerializedFMUstateSize", "canSerializeFMUstate is false");
}
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) {
    (void)s; (void)b; (void)n;
    return not_supported(c, "fmi2SerializeFMUstate", "canSerializeFMUstate is false");
}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) {
    (void)s; (void)b; (void)n;
    return not_supported(c, "fmi2DeSerializeFMUstate", "canSerializeFMUstate is false");
}
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference k[], size_t nk, const fmi2Real dk[], fmi2Real du[]) {
    (void)u; (void)nu; (void)k; (void)nk; (void)dk; (void)du;
    return not_supported(c, "fmi2GetDirectionalDerivative", "providesDirectionalDerivative is false");
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    MODEL_OR_ERROR;
    REQUIRE_PHASE(m->phase == STEP_MODE || m->phase == INITIALIZATION_MODE, "fmi2SetRealInputDerivatives");
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] != VR_F || order[i] != 1 || !isfinite(value[i])) {
            LOG_ERROR(m, "fmi2SetRealInputDerivatives: valueReference %u, order %d, value %.17g is not allowed: "
                      "allowed is order 1 of the input F (valueReference %d), finite", (unsigned)vr[i], (int)order[i],
                      value[i], VR_F);
            return fmi2Error;
        }
    }
    for (size_t i = 0; i < nvr; i++) m->slope = value[i];
    return fmi2OK;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    MODEL_OR_ERROR;
    for (size_t i = 0; i < nvr; i++) {
        if (model_output_derivative(m, vr[i], order[i], &value[i], "fmi2GetRealOutputDerivatives") != STATUS_OK)
            return fmi2Error;
    }
    return fmi2OK;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    (void)noSetFMUStatePriorToCurrentPoint;
    MODEL_OR_ERROR;
    REQUIRE_PHASE(m->phase == STEP_MODE, "fmi2DoStep");
    return (fmi2Status)model_do_step(m, currentCommunicationPoint, communicationStepSize, "fmi2DoStep");
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    return not_supported(c, "fmi2CancelStep", "doStep always completes synchronously");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Status *value) {
    (void)kind; (void)value;
    return not_supported(c, "fmi2GetStatus", "doStep never returns fmi2Pending");
}
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Real *value) {
    MODEL_OR_ERROR;
    if (kind != fmi2LastSuccessfulTime) {
        LOG_ERROR(m, "fmi2GetRealStatus: kind = %d is not allowed: allowed is fmi2LastSuccessfulTime", (int)kind);
        return fmi2Error;
    }
    *value = m->time;
    return fmi2OK;
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Integer *value) {
    (void)kind; (void)value;
    return not_supported(c, "fmi2GetIntegerStatus", "no integer status is defined");
}
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Boolean *value) {
    MODEL_OR_ERROR;
    if (kind != fmi2Terminated) {
        LOG_ERROR(m, "fmi2GetBooleanStatus: kind = %d is not allowed: allowed is fmi2Terminated", (int)kind);
        return fmi2Error;
    }
    *value = fmi2False;
    return fmi2OK;
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind kind, fmi2String *value) {
    (void)kind; (void)value;
    return not_supported(c, "fmi2GetStringStatus", "no string status is defined");
}
