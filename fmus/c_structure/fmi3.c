/*
 * c_structure's FMI 3.0 co-simulation layer over the model of model.h: the same FMU as fmi2.c,
 * built against the FMI 3.0 headers (the build writes its FMI 3.0 model description from the
 * same table, with the independent variable time at value reference N_REALS).
 *
 * FMI 3.0 has no input derivatives.  providesIntermediateUpdate: when the importer gave an
 * intermediateUpdate callback and asked for F as an intermediate variable, every RK4 stage calls
 * it (intermediateVariableSetRequested) and uses the F the importer sets there; otherwise F is
 * held over the step.  No event mode, no early return, no state saving.
 */
#include "fmi3Functions.h"
#include "model.h"

#define VR_TIME N_REALS

typedef struct {
    fmi3InstanceEnvironment environment;
    fmi3LogMessageCallback log_message;
    fmi3IntermediateUpdateCallback intermediate_update;  /* NULL: F is held over each step */
} Layer3;

static void log_fmi3(Model *m, int status, const char *category, const char *text) {
    const Layer3 *layer = (const Layer3 *)m->layer;
    if (layer->log_message != NULL) layer->log_message(layer->environment, (fmi3Status)status, category, text);
}

static double force_from_importer(Model *m, double t) {
    const Layer3 *layer = (const Layer3 *)m->layer;
    if (layer->intermediate_update != NULL) {
        fmi3Boolean early = fmi3False;
        fmi3Float64 early_time = t;
        layer->intermediate_update(layer->environment, t, fmi3True, fmi3False, fmi3False, fmi3False, &early,
                                   &early_time);
    }
    return m->r[VR_F];
}

#define MODEL_OR_ERROR            \
    Model *m = (Model *)instance; \
    if (m == NULL) return fmi3Error

#define REQUIRE_PHASE(condition, function)                                                             \
    if (!(condition)) {                                                                                \
        LOG_ERROR(m, "%s is not allowed in the current state (phase %d)", function, (int)m->phase);     \
        return fmi3Error;                                                                              \
    }

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[]) {
    (void)nCategories;
    (void)categories;
    MODEL_OR_ERROR;
    m->debug_logging = loggingOn;
    return fmi3OK;
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                         fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate) {
    (void)resourcePath;
    (void)visible;
    (void)earlyReturnAllowed;
    if (instanceName == NULL) return NULL;
    Model *m = model_new(instanceName);
    Layer3 *layer = calloc(1, sizeof *layer);
    if (m == NULL || layer == NULL) {
        model_free(m);
        free(layer);
        return NULL;
    }
    layer->environment = instanceEnvironment;
    layer->log_message = logMessage;
    m->layer = layer;
    m->log = log_fmi3;
    m->force_at = force_from_importer;
    m->debug_logging = loggingOn;
    for (size_t i = 0; i < nRequiredIntermediateVariables; i++) {
        if (requiredIntermediateVariables[i] != VR_F) {
            LOG_ERROR(m, "fmi3InstantiateCoSimulation: intermediate variable %u is not allowed: allowed is the "
                      "input F (valueReference %d)", (unsigned)requiredIntermediateVariables[i], VR_F);
            model_free(m);
            return NULL;
        }
        layer->intermediate_update = intermediateUpdate;
    }
    if (eventModeUsed) {
        LOG_ERROR(m, "fmi3InstantiateCoSimulation: eventModeUsed = true is not allowed: hasEventMode is false");
        model_free(m);
        return NULL;
    }
    if (instantiationToken == NULL || strcmp(instantiationToken, MODEL_GUID) != 0) {
        LOG_ERROR(m, "fmi3InstantiateCoSimulation: instantiationToken = %s does not match this binary's %s",
                  instantiationToken == NULL ? "(null)" : instantiationToken, MODEL_GUID);
        model_free(m);
        return NULL;
    }
    model_reset(m);
    return m;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage) {
    (void)instanceName; (void)instantiationToken; (void)resourcePath; (void)visible; (void)loggingOn;
    if (logMessage != NULL)
        logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                   "fmi3InstantiateModelExchange: c_structure is a co-simulation FMU");
    return NULL;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                               fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption) {
    (void)instanceName; (void)instantiationToken; (void)resourcePath; (void)visible; (void)loggingOn;
    (void)clockUpdate; (void)lockPreemption; (void)unlockPreemption;
    if (logMessage != NULL)
        logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                   "fmi3InstantiateScheduledExecution: c_structure is a co-simulation FMU");
    return NULL;
}

void fmi3FreeInstance(fmi3Instance instance) { model_free((Model *)instance); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    (void)toleranceDefined;
    (void)tolerance;
    MODEL_OR_ERROR;
    REQUIRE_PHASE(m->phase == INSTANTIATED, "fmi3EnterInitializationMode");
    if (!isfinite(startTime) || (stopTimeDefined && !(stopTime >= startTime))) {
        LOG_ERROR(m, "fmi3EnterInitializationMode: startTime = %.17g, stopTime = %.17g: need a finite start time "
                  "and stopTime >= startTime", startTime, stopTime);
        return (fmi3Status)model_fail(m, STATUS_ERROR);
    }
    m->start_time = m->time = startTime;
    m->phase = INITIALIZATION_MODE;
    model_initial_outputs(m);
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
    MODEL_OR_ERROR;
    REQUIRE_PHASE(m->phase == INITIALIZATION_MODE, "fmi3ExitInitializationMode");
    return (fmi3Status)model_exit_initialization(m, "fmi3ExitInitializationMode");
}

fmi3Status fmi3Terminate(fmi3Instance instance) {
    MODEL_OR_ERROR;
    REQUIRE_PHASE(m->phase == STEP_MODE, "fmi3Terminate");
    m->phase = TERMINATED;
    return fmi3OK;
}

fmi3Status fmi3Reset(fmi3Instance instance) {
    MODEL_OR_ERROR;
    model_reset(m);
    return fmi3OK;
}

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                          fmi3Float64 values[], size_t nValues) {
    MODEL_OR_ERROR;
    if (nValues != nValueReferences) {
        LOG_ERROR(m, "fmi3GetFloat64: nValues = %zu is not allowed: allowed is nValueReferences = %zu (scalars)",
                  nValues, nValueReferences);
        return fmi3Error;
    }
    for (size_t i = 0; i < nValueReferences; i++) {
        if (valueReferences[i] == VR_TIME) {
            values[i] = m->time;
        } else if (check_references(m, &valueReferences[i], 1, N_REALS, "fmi3GetFloat64") != STATUS_OK) {
            return fmi3Error;
        } else {
            values[i] = m->r[valueReferences[i]];
        }
    }
    return fmi3OK;
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                          const fmi3Float64 values[], size_t nValues) {
    MODEL_OR_ERROR;
    if (nValues != nValueReferences) {
        LOG_ERROR(m, "fmi3SetFloat64: nValues = %zu is not allowed: allowed is nValueReferences = %zu (scalars)",
                  nValues, nValueReferences);
        return fmi3Error;
    }
    return (fmi3Status)model_set_reals(m, valueReferences, nValueReferences, values, "fmi3SetFloat64");
}

static fmi3Status not_supported(fmi3Instance instance, const char *function, const char *why) {
    MODEL_OR_ERROR;
    LOG_ERROR(m, "%s is not supported: %s", function, why);
    return fmi3Error;
}

/* c_structure has only Float64 variables */
#define NO_VARIABLES_OF_TYPE(name, type)                                                                     \
    fmi3Status fmi3Get##name(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, type values[],  \
                             size_t nValues) {                                                               \
        (void)values; (void)nValues;                                                                         \
        MODEL_OR_ERROR;                                                                                      \
        return (fmi3Status)check_references(m, vr, nvr, 0, "fmi3Get" #name);                                \
    }                                                                                                        \
    fmi3Status fmi3Set##name(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,                \
                             const type values[], size_t nValues) {                                          \
        (void)values; (void)nValues;                                                                         \
        MODEL_OR_ERROR;                                                                                      \
        return (fmi3Status)check_references(m, vr, nvr, 0, "fmi3Set" #name);                                \
    }
NO_VARIABLES_OF_TYPE(Float32, fmi3Float32)
NO_VARIABLES_OF_TYPE(Int8, fmi3Int8)
NO_VARIABLES_OF_TYPE(UInt8, fmi3UInt8)
NO_VARIABLES_OF_TYPE(Int16, fmi3Int16)
NO_VARIABLES_OF_TYPE(UInt16, fmi3UInt16)
NO_VARIABLES_OF_TYPE(Int32, fmi3Int32)
NO_VARIABLES_OF_TYPE(UInt32, fmi3UInt32)
NO_VARIABLES_OF_TYPE(Int64, fmi3Int64)
NO_VARIABLES_OF_TYPE(UInt64, fmi3UInt64)
NO_VARIABLES_OF_TYPE(Boolean, fmi3Boolean)
NO_VARIABLES_OF_TYPE(String, fmi3String)

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, size_t valueSizes[],
                         fmi3Binary values[], size_t nValues) {
    (void)valueSizes; (void)values; (void)nValues;
    MODEL_OR_ERROR;
    return (fmi3Status)check_references(m, vr, nvr, 0, "fmi3GetBinary");
}
fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const size_t valueSizes[],
                         const fmi3Binary values[], size_t nValues) {
    (void)valueSizes; (void)values; (void)nValues;
    MODEL_OR_ERROR;
    return (fmi3Status)check_references(m, vr, nvr, 0, "fmi3SetBinary");
}

#define NO_CLOCKS "c_structure has no clocks"
fmi3Status fmi3GetClock(fmi3Instance i, const fmi3ValueReference vr[], size_t n, fmi3Clock v[]) {
    (void)vr; (void)n; (void)v; return not_supported(i, "fmi3GetClock", NO_CLOCKS);
}
fmi3Status fmi3SetClock(fmi3Instance i, const fmi3ValueReference vr[], size_t n, const fmi3Clock v[]) {
    (void)vr; (void)n; (void)v; return not_supported(i, "fmi3SetClock", NO_CLOCKS);
}
fmi3Status fmi3GetIntervalDecimal(fmi3Instance i, const fmi3ValueReference vr[], size_t n, fmi3Float64 x[],
                                  fmi3IntervalQualifier q[]) {
    (void)vr; (void)n; (void)x; (void)q; return not_supported(i, "fmi3GetIntervalDecimal", NO_CLOCKS);
}
fmi3Status fmi3GetIntervalFraction(fmi3Instance i, const fmi3ValueReference vr[], size_t n, fmi3UInt64 c[],
                                   fmi3UInt64 r[], fmi3IntervalQualifier q[]) {
    (void)vr; (void)n; (void)c; (void)r; (void)q; return not_supported(i, "fmi3GetIntervalFraction", NO_CLOCKS);
}
fmi3Status fmi3GetShiftDecimal(fmi3Instance i, const fmi3ValueReference vr[], size_t n, fmi3Float64 x[]) {
    (void)vr; (void)n; (void)x; return not_supported(i, "fmi3GetShiftDecimal", NO_CLOCKS);
}
fmi3Status fmi3GetShiftFraction(fmi3Instance i, const fmi3ValueReference vr[], size_t n, fmi3UInt64 c[],
                                fmi3UInt64 r[]) {
    (void)vr; (void)n; (void)c; (void)r; return not_supported(i, "fmi3GetShiftFraction", NO_CLOCKS);
}
fmi3Status fmi3SetIntervalDecimal(fmi3Instance i, const fmi3ValueReference vr[], size_t n, const fmi3Float64 x[]) {
    (void)vr; (void)n; (void)x; return not_supported(i, "fmi3SetIntervalDecimal", NO_CLOCKS);
}
fmi3Status fmi3SetIntervalFraction(fmi3Instance i, const fmi3ValueReference vr[], size_t n, const fmi3UInt64 c[],
                                   const fmi3UInt64 r[]) {
    (void)vr; (void)n; (void)c; (void)r; return not_supported(i, "fmi3SetIntervalFraction", NO_CLOCKS);
}
fmi3Status fmi3SetShiftDecimal(fmi3Instance i, const fmi3ValueReference vr[], size_t n, const fmi3Float64 x[]) {
    (void)vr; (void)n; (void)x; return not_supported(i, "fmi3SetShiftDecimal", NO_CLOCKS);
}
fmi3Status fmi3SetShiftFraction(fmi3Instance i, const fmi3ValueReference vr[], size_t n, const fmi3UInt64 c[],
                                const fmi3UInt64 r[]) {
    (void)vr; (void)n; (void)c; (void)r; return not_supported(i, "fmi3SetShiftFraction", NO_CLOCKS);
}
fmi3Status fmi3ActivateModelPartition(fmi3Instance i, fmi3ValueReference clockReference, fmi3Float64 activationTime) {
    (void)clockReference; (void)activationTime; return not_supported(i, "fmi3ActivateModelPartition", NO_CLOCKS);
}

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance i, fmi3ValueReference vr, size_t *n) {
    (void)vr; (void)n;
    return not_supported(i, "fmi3GetNumberOfVariableDependencies", "the model description lists the dependencies");
}
fmi3Status fmi3GetVariableDependencies(fmi3Instance i, fmi3ValueReference dependent, size_t e1[],
                                       fmi3ValueReference independents[], size_t e2[], fmi3DependencyKind kinds[],
                                       size_t n) {
    (void)dependent; (void)e1; (void)independents; (void)e2; (void)kinds; (void)n;
    return not_supported(i, "fmi3GetVariableDependencies", "the model description lists the dependencies");
}

#define NO_STATE "canGetAndSetFMUState is false"
fmi3Status fmi3GetFMUState(fmi3Instance i, fmi3FMUState *s) { (void)s; return not_supported(i, "fmi3GetFMUState", NO_STATE); }
fmi3Status fmi3SetFMUState(fmi3Instance i, fmi3FMUState s) { (void)s; return not_supported(i, "fmi3SetFMUState", NO_STATE); }
fmi3Status fmi3FreeFMUState(fmi3Instance i, fmi3FMUState *s) { (void)s; return not_supported(i, "fmi3FreeFMUState", NO_STATE); }
#define NO_SERIAL "canSerializeFMUState is false"
fmi3Status fmi3SerializedFMUStateSize(fmi3Instance i, fmi3FMUState s, size_t *n) {
    (void)s; (void)n; return not_supported(i, "fmi3SerializedFMUStateSize", NO_SERIAL);
}
fmi3Status fmi3SerializeFMUState(fmi3Instance i, fmi3FMUState s, fmi3Byte b[], size_t n) {
    (void)s; (void)b; (void)n; return not_supported(i, "fmi3SerializeFMUState", NO_SERIAL);
}
fmi3Status fmi3DeserializeFMUState(fmi3Instance i, const fmi3Byte b[], size_t n, fmi3FMUState *s) {
    (void)b; (void)n; (void)s; return not_supported(i, "fmi3DeserializeFMUState", NO_SERIAL);
}

#define NO_DERIVATIVES "providesDirectionalDerivatives and providesAdjointDerivatives are false"
fmi3Status fmi3GetDirectionalDerivative(fmi3Instance i, const fmi3ValueReference u[], size_t nu,
                                        const fmi3ValueReference k[], size_t nk, const fmi3Float64 seed[], size_t ns,
                                        fmi3Float64 sens[], size_t nsens) {
    (void)u; (void)nu; (void)k; (void)nk; (void)seed; (void)ns; (void)sens; (void)nsens;
    return not_supported(i, "fmi3GetDirectionalDerivative", NO_DERIVATIVES);
}
fmi3Status fmi3GetAdjointDerivative(fmi3Instance i, const fmi3ValueReference u[], size_t nu,
                                    const fmi3ValueReference k[], size_t nk, const fmi3Float64 seed[], size_t ns,
                                    fmi3Float64 sens[], size_t nsens) {
    (void)u; (void)nu; (void)k; (void)nk; (void)seed; (void)ns; (void)sens; (void)nsens;
    return not_supported(i, "fmi3GetAdjointDerivative", NO_DERIVATIVES);
}

#define NO_CONFIGURATION "c_structure has no structural parameters"
fmi3Status fmi3EnterConfigurationMode(fmi3Instance i) { return not_supported(i, "fmi3EnterConfigurationMode", NO_CONFIGURATION); }
fmi3Status fmi3ExitConfigurationMode(fmi3Instance i) { return not_supported(i, "fmi3ExitConfigurationMode", NO_CONFIGURATION); }

#define NO_EVENTS "hasEventMode is false"
fmi3Status fmi3EnterEventMode(fmi3Instance i) { return not_supported(i, "fmi3EnterEventMode", NO_EVENTS); }
fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance i) { return not_supported(i, "fmi3EvaluateDiscreteStates", NO_EVENTS); }
fmi3Status fmi3UpdateDiscreteStates(fmi3Instance i, fmi3Boolean *a, fmi3Boolean *b, fmi3Boolean *c, fmi3Boolean *d,
                                    fmi3Boolean *e, fmi3Float64 *f) {
    (void)a; (void)b; (void)c; (void)d; (void)e; (void)f; return not_supported(i, "fmi3UpdateDiscreteStates", NO_EVENTS);
}
fmi3Status fmi3EnterStepMode(fmi3Instance i) { return not_supported(i, "fmi3EnterStepMode", NO_EVENTS); }

#define NOT_ME "c_structure is a co-simulation FMU (no Model Exchange)"
fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance i) { return not_supported(i, "fmi3EnterContinuousTimeMode", NOT_ME); }
fmi3Status fmi3CompletedIntegratorStep(fmi3Instance i, fmi3Boolean a, fmi3Boolean *b, fmi3Boolean *c) {
    (void)a; (void)b; (void)c; return not_supported(i, "fmi3CompletedIntegratorStep", NOT_ME);
}
fmi3Status fmi3SetTime(fmi3Instance i, fmi3Float64 t) { (void)t; return not_supported(i, "fmi3SetTime", NOT_ME); }
fmi3Status fmi3SetContinuousStates(fmi3Instance i, const fmi3Float64 x[], size_t n) {
    (void)x; (void)n; return not_supported(i, "fmi3SetContinuousStates", NOT_ME);
}
fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance i, fmi3Float64 x[], size_t n) {
    (void)x; (void)n; return not_supported(i, "fmi3GetContinuousStateDerivatives", NOT_ME);
}
fmi3Status fmi3GetEventIndicators(fmi3Instance i, fmi3Float64 x[], size_t n) {
    (void)x; (void)n; return not_supported(i, "fmi3GetEventIndicators", NOT_ME);
}
fmi3Status fmi3GetContinuousStates(fmi3Instance i, fmi3Float64 x[], size_t n) {
    (void)x; (void)n; return not_supported(i, "fmi3GetContinuousStates", NOT_ME);
}
fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance i, fmi3Float64 x[], size_t n) {
    (void)x; (void)n; return not_supported(i, "fmi3GetNominalsOfContinuousStates", NOT_ME);
}
fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance i, size_t *n) {
    (void)n; return not_supported(i, "fmi3GetNumberOfEventIndicators", NOT_ME);
}
fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance i, size_t *n) {
    (void)n; return not_supported(i, "fmi3GetNumberOfContinuousStates", NOT_ME);
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, const fmi3Int32 orders[], fmi3Float64 values[],
                                    size_t nValues) {
    MODEL_OR_ERROR;
    if (nValues != nValueReferences) {
        LOG_ERROR(m, "fmi3GetOutputDerivatives: nValues = %zu is not allowed: allowed is %zu (scalars)", nValues,
                  nValueReferences);
        return fmi3Error;
    }
    for (size_t i = 0; i < nValueReferences; i++) {
        if (model_output_derivative(m, valueReferences[i], orders[i], &values[i], "fmi3GetOutputDerivatives") != STATUS_OK)
            return fmi3Error;
    }
    return fmi3OK;
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint, fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint, fmi3Boolean *eventHandlingNeeded,
                      fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime) {
    (void)noSetFMUStatePriorToCurrentPoint;
    MODEL_OR_ERROR;
    REQUIRE_PHASE(m->phase == STEP_MODE, "fmi3DoStep");
    int status = model_do_step(m, currentCommunicationPoint, communicationStepSize, "fmi3DoStep");
    if (eventHandlingNeeded != NULL) *eventHandlingNeeded = fmi3False;
    if (terminateSimulation != NULL) *terminateSimulation = fmi3False;
    if (earlyReturn != NULL) *earlyReturn = fmi3False;
    if (lastSuccessfulTime != NULL) *lastSuccessfulTime = m->time;
    return (fmi3Status)status;
}
