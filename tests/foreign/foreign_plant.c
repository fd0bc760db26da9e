/* ForeignPlant: an FMI 2.0 Co-Simulation plant that the project's FMI
 * layer does not build, to test the masters with an FMU of other names,
 * other units and another implementation (docs/fmus.md, "Foreign FMUs").
 *
 * The model (foreign_model.h) is the linear EHA of A(47) as a third-order
 * chain with Runge-Kutta substeps; the rod is measured without noise.
 *
 * The FMI 2.0 types and functions below are declared here from the text of
 * the standard (section 2.1); no header of the standard is used. */
#include "foreign_model.h"
#include <stdlib.h>
#include <string.h>
#include <stdio.h>

typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Char;
typedef const fmi2Char *fmi2String;
typedef char fmi2Byte;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef enum { fmi2DoStepStatus, fmi2PendingStatus, fmi2LastSuccessfulTime, fmi2Terminated } fmi2StatusKind;
typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
typedef void *(*fmi2CallbackAllocateMemory)(size_t, size_t);
typedef void (*fmi2CallbackFreeMemory)(void *);
typedef void (*fmi2StepFinished)(fmi2ComponentEnvironment, fmi2Status);
typedef struct {
    fmi2CallbackLogger logger;
    fmi2CallbackAllocateMemory allocateMemory;
    fmi2CallbackFreeMemory freeMemory;
    fmi2StepFinished stepFinished;
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

#define EXPORT __attribute__((visibility("default")))
#define GUID "{5b1f3c2e-foreign-plant-0001}"

/* value references (tests/foreign/ForeignPlant.xml) */
enum { VR_PUMP_SPEED, VR_POS, VR_VEL, VR_ACC, VR_POS_MM, VR_OK, VR_STEPS,
       VR_GAIN, VR_WN2, VR_2ZWN, VR_SUBSTEPS, VR_X0, N_VR };

typedef struct {
    fmi2CallbackFunctions cb;
    char name[64];
    Model m;
    int initializing;
} Plant;

/* The message goes out already formatted, with no '%' in it: a master
 * written in a language without C varargs reads the format alone. */
static void say(Plant *p, fmi2Status st, const char *msg) {
    if (p->cb.logger)
        p->cb.logger(p->cb.componentEnvironment, p->name, st, st == fmi2OK ? "log" : "logStatusError", msg);
}

EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }
EXPORT const char *fmi2GetVersion(void) { return "2.0"; }
EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cat[]) {
    (void)c; (void)on; (void)n; (void)cat;
    return fmi2OK;
}

EXPORT fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                                     const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    (void)resources; (void)visible; (void)logging;
    if (type != fmi2CoSimulation || !guid || strcmp(guid, GUID) != 0 || !cb) return NULL;
    Plant *p = calloc(1, sizeof *p);
    if (!p) return NULL;
    p->cb = *cb;
    snprintf(p->name, sizeof p->name, "%s", name ? name : "");
    model_defaults(&p->m);
    return p;
}

EXPORT void fmi2FreeInstance(fmi2Component c) { free(c); }

EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDef, fmi2Real tol, fmi2Real t0,
                                      fmi2Boolean stopDef, fmi2Real stop) {
    (void)c; (void)tolDef; (void)tol; (void)t0; (void)stopDef; (void)stop;
    return fmi2OK;
}

EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    ((Plant *)c)->initializing = 1;
    return fmi2OK;
}

EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Plant *p = c;
    p->initializing = 0;
    const char *why = model_start(&p->m);
    if (why) {
        say(p, fmi2Error, why);
        return fmi2Error;
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }
EXPORT fmi2Status fmi2Reset(fmi2Component c) { (void)c; return fmi2Error; }

static double real_of(const Plant *p, fmi2ValueReference vr, int *ok) {
    *ok = 1;
    switch (vr) {
    case VR_PUMP_SPEED: return p->m.u;
    case VR_POS: return p->m.x[0];
    case VR_VEL: return p->m.x[1];
    case VR_ACC: return p->m.x[2];
    case VR_POS_MM: return 1000.0 * p->m.x[0];
    case VR_GAIN: return p->m.gain;
    case VR_WN2: return p->m.wn2;
    case VR_2ZWN: return p->m.two_zeta_wn;
    case VR_X0: return p->m.x0;
    default: *ok = 0; return 0.0;
    }
}

EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    for (size_t i = 0; i < n; i++) {
        int ok;
        v[i] = real_of(c, vr[i], &ok);
        if (!ok) return fmi2Error;
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    Plant *p = c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case VR_PUMP_SPEED: p->m.u = v[i]; break;
        case VR_GAIN: p->m.gain = v[i]; break;
        case VR_WN2: p->m.wn2 = v[i]; break;
        case VR_2ZWN: p->m.two_zeta_wn = v[i]; break;
        case VR_X0: p->m.x0 = v[i]; break;
        default: say(p, fmi2Error, "fmi2SetReal: not a settable Real"); return fmi2Error;
        }
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    Plant *p = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == VR_STEPS) v[i] = p->m.steps;
        else if (vr[i] == VR_SUBSTEPS) v[i] = p->m.substeps;
        else return fmi2Error;
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    Plant *p = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == VR_SUBSTEPS) p->m.substeps = v[i];
        else return fmi2Error;
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
    (void)c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] != VR_OK) return fmi2Error;
        v[i] = 1;
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {
    (void)c; (void)vr; (void)v;
    return n == 0 ? fmi2OK : fmi2Error;
}

EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {
    (void)c; (void)vr; (void)v;
    return n == 0 ? fmi2OK : fmi2Error;
}

EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) {
    (void)c; (void)vr; (void)v;
    return n == 0 ? fmi2OK : fmi2Error;
}

EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noPrior) {
    Plant *p = c;
    (void)t; (void)noPrior;
    if (!model_step(&p->m, h)) {
        say(p, fmi2Discard, "the rod state is not finite");
        return fmi2Discard;
    }
    return fmi2OK;
}

/* Everything else of the standard's Co-Simulation interface: not supported. */
EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)c; (void)s; return fmi2Error; }
EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { (void)c; (void)s; return fmi2Error; }
EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)c; (void)s; return fmi2Error; }
EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) {
    (void)c; (void)s; (void)n;
    return fmi2Error;
}
EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) {
    (void)c; (void)s; (void)b; (void)n;
    return fmi2Error;
}
EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) {
    (void)c; (void)b; (void)n; (void)s;
    return fmi2Error;
}
EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                               const fmi2ValueReference z[], size_t nz, const fmi2Real dv[],
                                               fmi2Real dz[]) {
    (void)c; (void)u; (void)nu; (void)z; (void)nz; (void)dv; (void)dz;
    return fmi2Error;
}
EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                              const fmi2Integer order[], const fmi2Real v[]) {
    (void)c; (void)vr; (void)n; (void)order; (void)v;
    return fmi2Error;
}
EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                               const fmi2Integer order[], fmi2Real v[]) {
    (void)c; (void)vr; (void)n; (void)order; (void)v;
    return fmi2Error;
}
EXPORT fmi2Status fmi2CancelStep(fmi2Component c) { (void)c; return fmi2Error; }
EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind k, fmi2Status *v) {
    (void)c; (void)k; (void)v;
    return fmi2Discard;
}
EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real *v) {
    (void)c; (void)k; (void)v;
    return fmi2Discard;
}
EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind k, fmi2Integer *v) {
    (void)c; (void)k; (void)v;
    return fmi2Discard;
}
EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean *v) {
    (void)c; (void)k; (void)v;
    return fmi2Discard;
}
EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind k, fmi2String *v) {
    (void)c; (void)k; (void)v;
    return fmi2Discard;
}
