/* A do-nothing FMI 2.0 Co-Simulation FMU: the floor of what a call costs.
 *
 * Every common and Co-Simulation entry point of fmi2FunctionTypes.h is
 * exported (importers such as fmpy resolve them all at load time). Values
 * are kept in one array indexed by value reference; fmi2DoStep only moves
 * the time. No state machine, no argument checks beyond the index bound:
 * whatever our FMU costs above this is the price of its FMI layer and model.
 *
 *   gcc -O2 -shared -fPIC -o nullfmu.so nullfmu.c
 */
#include <stddef.h>
#include <stdlib.h>

typedef void *fmi2Component;
typedef unsigned int fmi2ValueReference;
typedef int fmi2Status; /* 0 fmi2OK, 3 fmi2Error */
#define NV 256

typedef struct {
    double real[NV];
    int integer[NV]; /* Integer and Boolean (fmi2Boolean is an int) */
    const char *string[NV];
    double time;
} Null;

#define API __attribute__((visibility("default")))
#define GETSET(T, field, Get, Set)                                                          \
    API fmi2Status Get(fmi2Component c, const fmi2ValueReference *vr, size_t n, T *v) {   \
        for (size_t k = 0; k < n; k++) {                                                 \
            if (vr[k] >= NV) return 3;                                                    \
            v[k] = ((Null *)c)->field[vr[k]];                                             \
        }                                                                                 \
        return 0;                                                                         \
    }                                                                                     \
    API fmi2Status Set(fmi2Component c, const fmi2ValueReference *vr, size_t n, const T *v) { \
        for (size_t k = 0; k < n; k++) {                                                 \
            if (vr[k] >= NV) return 3;                                                    \
            ((Null *)c)->field[vr[k]] = v[k];                                             \
        }                                                                                 \
        return 0;                                                                         \
    }
GETSET(double, real, fmi2GetReal, fmi2SetReal)
GETSET(int, integer, fmi2GetInteger, fmi2SetInteger)
GETSET(int, integer, fmi2GetBoolean, fmi2SetBoolean)
GETSET(const char *, string, fmi2GetString, fmi2SetString)

API const char *fmi2GetTypesPlatform(void) { return "default"; }
API const char *fmi2GetVersion(void) { return "2.0"; }
API fmi2Component fmi2Instantiate(const char *name, int type, const char *guid, const char *res,
                                  const void *callbacks, int visible, int logging) {
    (void)name, (void)type, (void)guid, (void)res, (void)callbacks, (void)visible, (void)logging;
    return calloc(1, sizeof(Null));
}
API void fmi2FreeInstance(fmi2Component c) { free(c); }
API fmi2Status fmi2DoStep(fmi2Component c, double t, double h, int no_set_prior) {
    (void)no_set_prior;
    ((Null *)c)->time = t + h;
    return 0;
}

/* The rest: accepted and ignored (fmi2OK), or not provided (fmi2Error). */
#define RETURN(status, name, ...) \
    API fmi2Status name(__VA_ARGS__) { return status; }
RETURN(0, fmi2SetDebugLogging, fmi2Component c, int on, size_t n, const char *const cat[])
RETURN(0, fmi2SetupExperiment, fmi2Component c, int tol_defined, double tol, double t0,
       int stop_defined, double stop)
RETURN(0, fmi2EnterInitializationMode, fmi2Component c)
RETURN(0, fmi2ExitInitializationMode, fmi2Component c)
RETURN(0, fmi2Terminate, fmi2Component c)
RETURN(0, fmi2Reset, fmi2Component c)
RETURN(3, fmi2GetFMUstate, fmi2Component c, void **s)
RETURN(3, fmi2SetFMUstate, fmi2Component c, void *s)
RETURN(3, fmi2FreeFMUstate, fmi2Component c, void **s)
RETURN(3, fmi2SerializedFMUstateSize, fmi2Component c, void *s, size_t *n)
RETURN(3, fmi2SerializeFMUstate, fmi2Component c, void *s, char *b, size_t n)
RETURN(3, fmi2DeSerializeFMUstate, fmi2Component c, const char *b, size_t n, void **s)
RETURN(3, fmi2GetDirectionalDerivative, fmi2Component c, const fmi2ValueReference *u, size_t nu,
       const fmi2ValueReference *z, size_t nz, const double *du, double *dz)
RETURN(3, fmi2SetRealInputDerivatives, fmi2Component c, const fmi2ValueReference *vr, size_t n,
       const int *order, const double *v)
RETURN(3, fmi2GetRealOutputDerivatives, fmi2Component c, const fmi2ValueReference *vr, size_t n,
       const int *order, double *v)
RETURN(0, fmi2CancelStep, fmi2Component c)
RETURN(3, fmi2GetStatus, fmi2Component c, int kind, fmi2Status *v)
RETURN(3, fmi2GetRealStatus, fmi2Component c, int kind, double *v)
RETURN(3, fmi2GetIntegerStatus, fmi2Component c, int kind, int *v)
RETURN(3, fmi2GetBooleanStatus, fmi2Component c, int kind, int *v)
RETURN(3, fmi2GetStringStatus, fmi2Component c, int kind, const char **v)
