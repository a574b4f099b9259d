/*
 * FMI 3.0 loader of a manipulator-cosim FMU: the counterpart of fmi2_loader.c for the
 * FMI 3.0 builds (pythonfmu3). The FMU's binaries/x86_64-linux/<id>.so; in each
 * fmi3Instantiate* it loads libpython (outside a Python process) and pythonfmu3's library
 * (<id>_pythonfmu.so) with loader_common.h, then forwards every FMI 3.0 call to it; if
 * either cannot be loaded it logs why (fmi3Error, logStatusError) and returns NULL.
 *
 * The forwarded functions and their C parameter types are the FMI 3.0 API as exported by
 * pythonfmu3 0.3.4 (75 functions; fmi3Status is an int, fmi3Boolean a _Bool, value
 * references unsigned int, sizes size_t, instances, states and callbacks pointers).
 */
#include "loader_common.h"

typedef void (*fmi3LogMessageCallback)(void *environment, int status, const char *category,
                                       const char *message);

/* Every forwarded function returning an fmi3Status: name, parameters, arguments. */
#define FMI3_FUNCTIONS(X) \
    X(fmi3ActivateModelPartition, (void * instance, unsigned int clockReference, double activationTime), (instance, clockReference, activationTime)) \
    X(fmi3CompletedIntegratorStep, (void * instance, _Bool noSetFMUStatePriorToCurrentPoint, _Bool * enterEventMode, _Bool * terminateSimulation), (instance, noSetFMUStatePriorToCurrentPoint, enterEventMode, terminateSimulation)) \
    X(fmi3DeserializeFMUState, (void * instance, unsigned char * serializedState, size_t size, void * * FMUState), (instance, serializedState, size, FMUState)) \
    X(fmi3DoStep, (void * instance, double currentCommunicationPoint, double communicationStepSize, _Bool noSetFMUStatePriorToCurrentPoint, _Bool * eventHandlingNeeded, _Bool * terminateSimulation, _Bool * earlyReturn, double * lastSuccessfulTime), (instance, currentCommunicationPoint, communicationStepSize, noSetFMUStatePriorToCurrentPoint, eventHandlingNeeded, terminateSimulation, earlyReturn, lastSuccessfulTime)) \
    X(fmi3EnterConfigurationMode, (void * instance), (instance)) \
    X(fmi3EnterContinuousTimeMode, (void * instance), (instance)) \
    X(fmi3EnterEventMode, (void * instance), (instance)) \
    X(fmi3EnterInitializationMode, (void * instance, _Bool toleranceDefined, double tolerance, double startTime, _Bool stopTimeDefined, double stopTime), (instance, toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime)) \
    X(fmi3EnterStepMode, (void * instance), (instance)) \
    X(fmi3EvaluateDiscreteStates, (void * instance), (instance)) \
    X(fmi3ExitConfigurationMode, (void * instance), (instance)) \
    X(fmi3ExitInitializationMode, (void * instance), (instance)) \
    X(fmi3FreeFMUState, (void * instance, void * * FMUState), (instance, FMUState)) \
    X(fmi3GetAdjointDerivative, (void * instance, unsigned int * unknowns, size_t nUnknowns, unsigned int * knowns, size_t nKnowns, double * seed, size_t nSeed, double * sensitivity, size_t nSensitivity), (instance, unknowns, nUnknowns, knowns, nKnowns, seed, nSeed, sensitivity, nSensitivity)) \
    X(fmi3GetBinary, (void * instance, unsigned int * valueReferences, size_t nValueReferences, size_t * valueSizes, unsigned char ** values, size_t nValues), (instance, valueReferences, nValueReferences, valueSizes, values, nValues)) \
    X(fmi3GetBoolean, (void * instance, unsigned int * valueReferences, size_t nValueReferences, _Bool * values, size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3GetClock, (void * instance, unsigned int * valueReferences, size_t nValueReferences, _Bool * values), (instance, valueReferences, nValueReferences, values)) \
    X(fmi3GetContinuousStateDerivatives, (void * instance, double * derivatives, size_t nContinuousStates), (instance, derivatives, nContinuousStates)) \
    X(fmi3GetContinuousStates, (void * instance, double * continuousStates, size_t nContinuousStates), (instance, continuousStates, nContinuousStates)) \
    X(fmi3GetDirectionalDerivative, (void * instance, unsigned int * unknowns, size_t nUnknowns, unsigned int * knowns, size_t nKnowns, double * seed, size_t nSeed, double * sensitivity, size_t nSensitivity), (instance, unknowns, nUnknowns, knowns, nKnowns, seed, nSeed, sensitivity, nSensitivity)) \
    X(fmi3GetEventIndicators, (void * instance, double * eventIndicators, size_t nEventIndicators), (instance, eventIndicators, nEventIndicators)) \
    X(fmi3GetFMUState, (void * instance, void * * FMUState), (instance, FMUState)) \
    X(fmi3GetFloat32, (void * instance, unsigned int * valueReferences, size_t nValueReferences, float * values, size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3GetFloat64, (void * instance, unsigned int * valueReferences, size_t nValueReferences, double * values, size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3GetInt16, (void * instance, unsigned int * valueReferences, size_t nValueReferences, short * values, size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3GetInt32, (void * instance, unsigned int * valueReferences, size_t nValueReferences, int * values, size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3GetInt64, (void * instance, unsigned int * valueReferences, size_t nValueReferences, long * values, size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3GetInt8, (void * instance, unsigned int * valueReferences, size_t nValueReferences, signed char * values, size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3GetIntervalDecimal, (void * instance, unsigned int * valueReferences, size_t nValueReferences, double * intervals, int * qualifiers), (instance, valueReferences, nValueReferences, intervals, qualifiers)) \
    X(fmi3GetIntervalFraction, (void * instance, unsigned int * valueReferences, size_t nValueReferences, size_t * counters, size_t * resolutions, int * qualifiers), (instance, valueReferences, nValueReferences, counters, resolutions, qualifiers)) \
    X(fmi3GetNominalsOfContinuousStates, (void * instance, double * nominals, size_t nContinuousStates), (instance, nominals, nContinuousStates)) \
    X(fmi3GetNumberOfContinuousStates, (void * instance, size_t * nContinuousStates), (instance, nContinuousStates)) \
    X(fmi3GetNumberOfEventIndicators, (void * instance, size_t * nEventIndicators), (instance, nEventIndicators)) \
    X(fmi3GetNumberOfVariableDependencies, (void * instance, unsigned int valueReference, size_t * nDependencies), (instance, valueReference, nDependencies)) \
    X(fmi3GetOutputDerivatives, (void * instance, unsigned int * valueReferences, size_t nValueReferences, int * orders, double * values, size_t nValues), (instance, valueReferences, nValueReferences, orders, values, nValues)) \
    X(fmi3GetShiftDecimal, (void * instance, unsigned int * valueReferences, size_t nValueReferences, double * shifts), (instance, valueReferences, nValueReferences, shifts)) \
    X(fmi3GetShiftFraction, (void * instance, unsigned int * valueReferences, size_t nValueReferences, size_t * counters, size_t * resolutions), (instance, valueReferences, nValueReferences, counters, resolutions)) \
    X(fmi3GetString, (void * instance, unsigned int * valueReferences, size_t nValueReferences, const char * * values, size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3GetUInt16, (void * instance, unsigned int * valueReferences, size_t nValueReferences, unsigned short * values, size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3GetUInt32, (void * instance, unsigned int * valueReferences, size_t nValueReferences, unsigned int * values, size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3GetUInt64, (void * instance, unsigned int * valueReferences, size_t nValueReferences, size_t * values, size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3GetUInt8, (void * instance, unsigned int * valueReferences, size_t nValueReferences, unsigned char * values, size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3GetVariableDependencies, (void * instance, unsigned int dependent, size_t * elementIndicesOfDependent, unsigned int * independents, size_t * elementIndicesOfIndependents, int * dependencyKinds, size_t nDependencies), (instance, dependent, elementIndicesOfDependent, independents, elementIndicesOfIndependents, dependencyKinds, nDependencies)) \
    X(fmi3Reset, (void * instance), (instance)) \
    X(fmi3SerializeFMUState, (void * instance, void * FMUState, unsigned char * serializedState, size_t size), (instance, FMUState, serializedState, size)) \
    X(fmi3SerializedFMUStateSize, (void * instance, void * FMUState, size_t * size), (instance, FMUState, size)) \
    X(fmi3SetBinary, (void * instance, unsigned int * valueReferences, size_t nValueReferences, size_t * valueSizes, unsigned char ** values, size_t nValues), (instance, valueReferences, nValueReferences, valueSizes, values, nValues)) \
    X(fmi3SetBoolean, (void * instance, unsigned int * valueReferences, size_t nValueReferences, _Bool * values, size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3SetClock, (void * instance, unsigned int * valueReferences, size_t nValueReferences, _Bool * values), (instance, valueReferences, nValueReferences, values)) \
    X(fmi3SetContinuousStates, (void * instance, double * continuousStates, size_t nContinuousStates), (instance, continuousStates, nContinuousStates)) \
    X(fmi3SetDebugLogging, (void * instance, _Bool loggingOn, size_t nCategories, const char * * categories), (instance, loggingOn, nCategories, categories)) \
    X(fmi3SetFMUState, (void * instance, void * FMUState), (instance, FMUState)) \
    X(fmi3SetFloat32, (void * instance, unsigned int * valueReferences, size_t nValueReferences, float * values, size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3SetFloat64, (void * instance, unsigned int * valueReferences, size_t nValueReferences, double * values, size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3SetInt16, (void * instance, unsigned int * valueReferences, size_t nValueReferences, short * values, size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3SetInt32, (void * instance, unsigned int * valueReferences, size_t nValueReferences, int * values, size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3SetInt64, (void * instance, unsigned int * valueReferences, size_t nValueReferences, long * values, size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3SetInt8, (void * instance, unsigned int * valueReferences, size_t nValueReferences, signed char * values, size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3SetIntervalDecimal, (void * instance, unsigned int * valueReferences, size_t nValueReferences, double * intervals), (instance, valueReferences, nValueReferences, intervals)) \
    X(fmi3SetIntervalFraction, (void * instance, unsigned int * valueReferences, size_t nValueReferences, size_t * counters, size_t * resolutions), (instance, valueReferences, nValueReferences, counters, resolutions)) \
    X(fmi3SetShiftDecimal, (void * instance, unsigned int * valueReferences, size_t nValueReferences, double * shifts), (instance, valueReferences, nValueReferences, shifts)) \
    X(fmi3SetShiftFraction, (void * instance, unsigned int * valueReferences, size_t nValueReferences, size_t * counters, size_t * resolutions), (instance, valueReferences, nValueReferences, counters, resolutions)) \
    X(fmi3SetString, (void * instance, unsigned int * valueReferences, size_t nValueReferences, const char * * values, size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3SetTime, (void * instance, double time), (instance, time)) \
    X(fmi3SetUInt16, (void * instance, unsigned int * valueReferences, size_t nValueReferences, unsigned short * values, size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3SetUInt32, (void * instance, unsigned int * valueReferences, size_t nValueReferences, unsigned int * values, size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3SetUInt64, (void * instance, unsigned int * valueReferences, size_t nValueReferences, size_t * values, size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3SetUInt8, (void * instance, unsigned int * valueReferences, size_t nValueReferences, unsigned char * values, size_t nValues), (instance, valueReferences, nValueReferences, values, nValues)) \
    X(fmi3Terminate, (void * instance), (instance)) \
    X(fmi3UpdateDiscreteStates, (void * instance, _Bool * discreteStatesNeedUpdate, _Bool * terminateSimulation, _Bool * nominalsOfContinuousStatesChanged, _Bool * valuesOfContinuousStatesChanged, _Bool * nextEventTimeDefined, double * nextEventTime), (instance, discreteStatesNeedUpdate, terminateSimulation, nominalsOfContinuousStatesChanged, valuesOfContinuousStatesChanged, nextEventTimeDefined, nextEventTime))

#define POINTER(name, params, args) static int (*real_##name) params;
FMI3_FUNCTIONS(POINTER)
static void (*real_fmi3FreeInstance)(void *);
static void *library;

#define FORWARD(name, params, args) \
    EXPORT int name params { return real_##name ? real_##name args : 3; /* fmi3Error */ }
FMI3_FUNCTIONS(FORWARD)

EXPORT const char *fmi3GetVersion(void) { return "3.0"; }

EXPORT void fmi3FreeInstance(void *instance) {
    if (real_fmi3FreeInstance != NULL) real_fmi3FreeInstance(instance);
}

/* Loads libpython and pythonfmu3's library once; 0 (reason logged) if that failed. */
static int load(const char *resources, void *environment, void *log, const char *instance) {
    char why[8192];
    if (library != NULL) return 1;
    library = mcosim_load(resources ? resources : ".", (void *)&load, why, sizeof why);
    if (library == NULL) {
        if (log != NULL) {
            char message[8400];
            snprintf(message, sizeof message, "%s: %s", instance ? instance : "", why);
            ((fmi3LogMessageCallback)log)(environment, 3, "logStatusError", message);
        }
        return 0;
    }
#define RESOLVE(name, params, args) real_##name = (int (*) params)dlsym(library, #name);
    FMI3_FUNCTIONS(RESOLVE)
    real_fmi3FreeInstance = (void (*)(void *))dlsym(library, "fmi3FreeInstance");
    return 1;
}

EXPORT void *fmi3InstantiateCoSimulation(
        const char *instanceName, const char *instantiationToken, const char *resourcePath,
        _Bool visible, _Bool loggingOn, _Bool eventModeUsed, _Bool earlyReturnAllowed,
        const unsigned int *requiredIntermediateVariables, size_t nRequiredIntermediateVariables,
        void *instanceEnvironment, void *logMessage, void *intermediateUpdate) {
    if (!load(resourcePath, instanceEnvironment, logMessage, instanceName)) return NULL;
    void *(*real)(const char *, const char *, const char *, _Bool, _Bool, _Bool, _Bool,
                  const unsigned int *, size_t, void *, void *, void *) =
        dlsym(library, "fmi3InstantiateCoSimulation");
    return real ? real(instanceName, instantiationToken, resourcePath, visible, loggingOn,
                       eventModeUsed, earlyReturnAllowed, requiredIntermediateVariables,
                       nRequiredIntermediateVariables, instanceEnvironment, logMessage,
                       intermediateUpdate) : NULL;
}

EXPORT void *fmi3InstantiateModelExchange(
        const char *instanceName, const char *instantiationToken, const char *resourcePath,
        _Bool visible, _Bool loggingOn, void *instanceEnvironment, void *logMessage) {
    if (!load(resourcePath, instanceEnvironment, logMessage, instanceName)) return NULL;
    void *(*real)(const char *, const char *, const char *, _Bool, _Bool, void *, void *) =
        dlsym(library, "fmi3InstantiateModelExchange");
    return real ? real(instanceName, instantiationToken, resourcePath, visible, loggingOn,
                       instanceEnvironment, logMessage) : NULL;
}

EXPORT void *fmi3InstantiateScheduledExecution(
        const char *instanceName, const char *instantiationToken, const char *resourcePath,
        _Bool visible, _Bool loggingOn, void *instanceEnvironment, void *logMessage,
        void *clockUpdate, void *lockPreemption, void *unlockPreemption) {
    if (!load(resourcePath, instanceEnvironment, logMessage, instanceName)) return NULL;
    void *(*real)(const char *, const char *, const char *, _Bool, _Bool, void *, void *,
                  void *, void *, void *) = dlsym(library, "fmi3InstantiateScheduledExecution");
    return real ? real(instanceName, instantiationToken, resourcePath, visible, loggingOn,
                       instanceEnvironment, logMessage, clockUpdate, lockPreemption,
                       unlockPreemption) : NULL;
}
