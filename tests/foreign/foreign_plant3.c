/* ForeignPlant3: the foreign test plant (foreign_model.h) as an FMI 3.0
 * Co-Simulation FMU, with the names and value references of ForeignPlant
 * (tests/foreign/ForeignPlant3.xml). Only what a Co-Simulation master
 * without events needs: instantiate, initialise, Float64 / Int32 /
 * Boolean get and set, doStep, terminate, free. The FMI 3.0 types are
 * declared here from the text of the standard (section 2.2). */
#include "foreign_model.h"
#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *fmi3Instance;
typedef void *fmi3InstanceEnvironment;
typedef unsigned int fmi3ValueReference;
typedef enum { fmi3OK, fmi3Warning, fmi3Discard, fmi3Error, fmi3Fatal } fmi3Status;
typedef void (*fmi3LogMessageCallback)(fmi3InstanceEnvironment, fmi3Status, const char *, const char *);
typedef void (*fmi3IntermediateUpdateCallback)(void);

#define EXPORT __attribute__((visibility("default")))
#define TOKEN "{5b1f3c2e-foreign-plant-0003}"

enum { VR_PUMP_SPEED, VR_POS, VR_VEL, VR_ACC, VR_POS_MM, VR_OK, VR_STEPS,
       VR_GAIN, VR_WN2, VR_2ZWN, VR_SUBSTEPS, VR_X0 };

typedef struct {
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
    Model m;
} Plant;

static void say(Plant *p, fmi3Status st, const char *msg) {
    if (p->log) p->log(p->env, st, "logStatusError", msg);
}

EXPORT const char *fmi3GetVersion(void) { return "3.0"; }

EXPORT fmi3Instance fmi3InstantiateCoSimulation(const char *name, const char *token, const char *resources,
                                                bool visible, bool logging, bool eventMode, bool earlyReturn,
                                                const fmi3ValueReference required[], size_t nRequired,
                                                fmi3InstanceEnvironment env, fmi3LogMessageCallback log,
                                                fmi3IntermediateUpdateCallback update) {
    (void)name; (void)resources; (void)visible; (void)logging; (void)earlyReturn; (void)required;
    (void)nRequired; (void)update;
    if (!token || strcmp(token, TOKEN) != 0 || eventMode) return NULL;
    Plant *p = calloc(1, sizeof *p);
    if (!p) return NULL;
    p->env = env;
    p->log = log;
    model_defaults(&p->m);
    return p;
}

EXPORT void fmi3FreeInstance(fmi3Instance c) { free(c); }

EXPORT fmi3Status fmi3EnterInitializationMode(fmi3Instance c, bool tolDef, double tol, double t0, bool stopDef,
                                              double stop) {
    (void)c; (void)tolDef; (void)tol; (void)t0; (void)stopDef; (void)stop;
    return fmi3OK;
}

EXPORT fmi3Status fmi3ExitInitializationMode(fmi3Instance c) {
    Plant *p = c;
    const char *why = model_start(&p->m);
    if (why) {
        say(p, fmi3Error, why);
        return fmi3Error;
    }
    return fmi3OK;
}

EXPORT fmi3Status fmi3Terminate(fmi3Instance c) { (void)c; return fmi3OK; }

EXPORT fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, double v[], size_t nv) {
    Plant *p = c;
    if (nv != n) return fmi3Error;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case VR_PUMP_SPEED: v[i] = p->m.u; break;
        case VR_POS: v[i] = p->m.x[0]; break;
        case VR_VEL: v[i] = p->m.x[1]; break;
        case VR_ACC: v[i] = p->m.x[2]; break;
        case VR_POS_MM: v[i] = 1000.0 * p->m.x[0]; break;
        case VR_GAIN: v[i] = p->m.gain; break;
        case VR_WN2: v[i] = p->m.wn2; break;
        case VR_2ZWN: v[i] = p->m.two_zeta_wn; break;
        case VR_X0: v[i] = p->m.x0; break;
        default: return fmi3Error;
        }
    }
    return fmi3OK;
}

EXPORT fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const double v[],
                                 size_t nv) {
    Plant *p = c;
    if (nv != n) return fmi3Error;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case VR_PUMP_SPEED: p->m.u = v[i]; break;
        case VR_GAIN: p->m.gain = v[i]; break;
        case VR_WN2: p->m.wn2 = v[i]; break;
        case VR_2ZWN: p->m.two_zeta_wn = v[i]; break;
        case VR_X0: p->m.x0 = v[i]; break;
        default: say(p, fmi3Error, "fmi3SetFloat64: not a settable Float64"); return fmi3Error;
        }
    }
    return fmi3OK;
}

EXPORT fmi3Status fmi3GetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t n, int v[], size_t nv) {
    Plant *p = c;
    if (nv != n) return fmi3Error;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == VR_STEPS) v[i] = p->m.steps;
        else if (vr[i] == VR_SUBSTEPS) v[i] = p->m.substeps;
        else return fmi3Error;
    }
    return fmi3OK;
}

EXPORT fmi3Status fmi3SetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const int v[], size_t nv) {
    Plant *p = c;
    if (nv != n) return fmi3Error;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == VR_SUBSTEPS) p->m.substeps = v[i];
        else return fmi3Error;
    }
    return fmi3OK;
}

EXPORT fmi3Status fmi3GetBoolean(fmi3Instance c, const fmi3ValueReference vr[], size_t n, bool v[], size_t nv) {
    (void)c;
    if (nv != n) return fmi3Error;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] != VR_OK) return fmi3Error;
        v[i] = true;
    }
    return fmi3OK;
}

EXPORT fmi3Status fmi3SetBoolean(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const bool v[], size_t nv) {
    (void)c; (void)vr; (void)v; (void)nv;
    return n == 0 ? fmi3OK : fmi3Error;
}

EXPORT fmi3Status fmi3DoStep(fmi3Instance c, double t, double h, bool noPrior, bool *eventNeeded, bool *terminate,
                             bool *early, double *last) {
    Plant *p = c;
    (void)noPrior;
    *eventNeeded = false;
    *terminate = false;
    *early = false;
    if (!model_step(&p->m, h)) {
        *last = t;
        say(p, fmi3Discard, "the rod state is not finite");
        return fmi3Discard;
    }
    *last = t + h;
    return fmi3OK;
}

/* The rest of the standard's functions: not provided (fmi3Error, or NULL
 * for the other interfaces' instantiation). Never called by a Co-Simulation
 * master; defined because importers such as fmpy bind every function when
 * they load the library. Declared without a prototype: any arguments. */
#define NOT_PROVIDED(name) EXPORT fmi3Status name() { return fmi3Error; }
EXPORT void *fmi3InstantiateModelExchange() { return NULL; }
EXPORT void *fmi3InstantiateScheduledExecution() { return NULL; }
NOT_PROVIDED(fmi3SetDebugLogging)
NOT_PROVIDED(fmi3Reset)
NOT_PROVIDED(fmi3EnterEventMode)
NOT_PROVIDED(fmi3EnterStepMode)
NOT_PROVIDED(fmi3EnterConfigurationMode)
NOT_PROVIDED(fmi3ExitConfigurationMode)
NOT_PROVIDED(fmi3EnterContinuousTimeMode)
NOT_PROVIDED(fmi3CompletedIntegratorStep)
NOT_PROVIDED(fmi3ActivateModelPartition)
NOT_PROVIDED(fmi3EvaluateDiscreteStates)
NOT_PROVIDED(fmi3UpdateDiscreteStates)
NOT_PROVIDED(fmi3GetFloat32)
NOT_PROVIDED(fmi3SetFloat32)
NOT_PROVIDED(fmi3GetInt8)
NOT_PROVIDED(fmi3SetInt8)
NOT_PROVIDED(fmi3GetUInt8)
NOT_PROVIDED(fmi3SetUInt8)
NOT_PROVIDED(fmi3GetInt16)
NOT_PROVIDED(fmi3SetInt16)
NOT_PROVIDED(fmi3GetUInt16)
NOT_PROVIDED(fmi3SetUInt16)
NOT_PROVIDED(fmi3GetUInt32)
NOT_PROVIDED(fmi3SetUInt32)
NOT_PROVIDED(fmi3GetInt64)
NOT_PROVIDED(fmi3SetInt64)
NOT_PROVIDED(fmi3GetUInt64)
NOT_PROVIDED(fmi3SetUInt64)
NOT_PROVIDED(fmi3GetString)
NOT_PROVIDED(fmi3SetString)
NOT_PROVIDED(fmi3GetBinary)
NOT_PROVIDED(fmi3SetBinary)
NOT_PROVIDED(fmi3GetClock)
NOT_PROVIDED(fmi3SetClock)
NOT_PROVIDED(fmi3GetIntervalDecimal)
NOT_PROVIDED(fmi3GetIntervalFraction)
NOT_PROVIDED(fmi3SetIntervalDecimal)
NOT_PROVIDED(fmi3SetIntervalFraction)
NOT_PROVIDED(fmi3GetShiftDecimal)
NOT_PROVIDED(fmi3GetShiftFraction)
NOT_PROVIDED(fmi3SetShiftDecimal)
NOT_PROVIDED(fmi3SetShiftFraction)
NOT_PROVIDED(fmi3GetNumberOfVariableDependencies)
NOT_PROVIDED(fmi3GetVariableDependencies)
NOT_PROVIDED(fmi3GetFMUState)
NOT_PROVIDED(fmi3SetFMUState)
NOT_PROVIDED(fmi3FreeFMUState)
NOT_PROVIDED(fmi3SerializedFMUStateSize)
NOT_PROVIDED(fmi3SerializeFMUState)
NOT_PROVIDED(fmi3DeserializeFMUState)
NOT_PROVIDED(fmi3GetDirectionalDerivative)
NOT_PROVIDED(fmi3GetAdjointDerivative)
NOT_PROVIDED(fmi3GetOutputDerivatives)
NOT_PROVIDED(fmi3SetTime)
NOT_PROVIDED(fmi3SetContinuousStates)
NOT_PROVIDED(fmi3GetContinuousStateDerivatives)
NOT_PROVIDED(fmi3GetEventIndicators)
NOT_PROVIDED(fmi3GetContinuousStates)
NOT_PROVIDED(fmi3GetNominalsOfContinuousStates)
NOT_PROVIDED(fmi3GetNumberOfEventIndicators)
NOT_PROVIDED(fmi3GetNumberOfContinuousStates)
