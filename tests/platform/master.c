/*
 * A minimal FMI 2.0 and FMI 3.0 Co-Simulation master in portable C, compiled
 * for every platform the FMUs carry (native gcc, x86_64-w64-mingw32-gcc for
 * Wine, aarch64-linux-gnu-gcc for qemu-user), so that each platform's binary
 * of each FMI version is driven by the same code.
 *
 *   master JOBFILE
 *
 * The job file (written by tests/platform.rs) is a list of lines:
 *
 *   fmi 2|3               the FMI version of the binaries (default 2)
 *   lib c PATH            the controller's binary (binaries/<platform>/EhaController.*)
 *   lib p PATH            the plant's binary
 *   token c TOKEN         guid (2.0) or instantiationToken (3.0) of each modelDescription.xml
 *   token p TOKEN
 *   vrs c_in N vr...      controller inputs z_pos, z_vel, z_acc
 *   vrs c_out N vr...     controller outputs u, xhat_*, ref_*, s, k_*
 *   vrs p_in N vr...      plant input u
 *   vrs p_out N vr...     plant outputs x_pos, x_vel, x_acc, z_pos, z_vel
 *   run NAME OUTFILE STEPS HBITS     start a closed loop (h as 16 hex digits of its bits)
 *   set c|p r|i|b VR VALUE           a parameter (r: 16 hex digits of the f64 bits)
 *   go                               simulate STEPS steps, write OUTFILE
 *   cycles N                         N load / instantiate / free / unload cycles
 *
 * Both versions make the same calls in the same order, each through its
 * version's export (NAMES below): instantiate (no logging, not visible; 3.0:
 * no event mode, no early return, no intermediate update), set up and enter
 * Initialization Mode (no tolerance, start 0, no stop time: 2.0's
 * fmi2SetupExperiment is part of fmi3EnterInitializationMode), the
 * parameters, exit Initialization Mode, then the steps, terminate, free.
 * A closed loop is the Gauss-Seidel order of the native loop (plant outputs
 * -> controller doStep -> plant doStep, h = Ts, t = k h): each row of
 * OUTFILE is t, u, x_pos, x_vel, x_acc, z_pos, z_vel, xhat_*, ref_*, s, k_*
 * as little-endian IEEE doubles, so files from different platforms and FMI
 * versions compare byte for byte. Exit code 0 on success; any FMI status
 * other than OK or Warning ends the run with a message on stderr and exit
 * code 1, and so does an fmi3DoStep that asks for event handling, returns
 * early, terminates or reports a lastSuccessfulTime other than t + h.
 */
#include <stdarg.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef _WIN32
#include <windows.h>
typedef HMODULE lib_t;
static lib_t lib_open(const char *p) { return LoadLibraryA(p); }
static void *lib_sym(lib_t l, const char *s) { return (void *)GetProcAddress(l, s); }
static int lib_close(lib_t l) { return FreeLibrary(l) ? 0 : 1; }
static const char *lib_error(void) {
    static char buf[64];
    snprintf(buf, sizeof buf, "Windows error %lu", (unsigned long)GetLastError());
    return buf;
}
/* Bytes in use on the process heap (where Rust's allocator puts everything
 * on Windows), in kB: memory a DLL left allocated after its unload stays here. */
static long memory_kb(void) {
    PROCESS_HEAP_ENTRY e;
    HANDLE heap = GetProcessHeap();
    unsigned long long busy = 0;
    e.lpData = NULL;
    if (!HeapLock(heap)) return -1;
    while (HeapWalk(heap, &e))
        if (e.wFlags & PROCESS_HEAP_ENTRY_BUSY) busy += e.cbData;
    HeapUnlock(heap);
    return (long)(busy / 1024);
}
#else
#include <dlfcn.h>
typedef void *lib_t;
static lib_t lib_open(const char *p) { return dlopen(p, RTLD_NOW | RTLD_LOCAL); }
static void *lib_sym(lib_t l, const char *s) { return dlsym(l, s); }
static int lib_close(lib_t l) { return dlclose(l); }
static const char *lib_error(void) { const char *e = dlerror(); return e ? e : "?"; }
static long memory_kb(void) {
    /* resident set of /proc/self/statm, in kB */
    long pages = -1, rss = -1;
    FILE *f = fopen("/proc/self/statm", "r");
    if (!f) return -1;
    if (fscanf(f, "%ld %ld", &pages, &rss) != 2) rss = -1;
    fclose(f);
    return rss < 0 ? -1 : rss * 4;
}
#endif

/* The FMI 2.0 declarations this master needs (fmi2TypesPlatform.h, fmi2FunctionTypes.h). */
typedef void *fmi2Component;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef int fmi2Status; /* 0 OK, 1 Warning, 2 Discard, 3 Error, 4 Fatal, 5 Pending */
typedef struct {
    void (*logger)(void *, const char *, fmi2Status, const char *, const char *, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(void *, fmi2Status);
    void *componentEnvironment;
} fmi2CallbackFunctions;
typedef fmi2Component (*fmi2InstantiateTYPE)(const char *, int, const char *, const char *,
                                             const fmi2CallbackFunctions *, fmi2Boolean,
                                             fmi2Boolean);
typedef fmi2Status (*fmi2SetupExperimentTYPE)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real,
                                              fmi2Boolean, fmi2Real);
typedef fmi2Status (*fmi2GetRealTYPE)(fmi2Component, const fmi2ValueReference *, size_t,
                                      fmi2Real *);
typedef fmi2Status (*fmi2SetRealTYPE)(fmi2Component, const fmi2ValueReference *, size_t,
                                      const fmi2Real *);
typedef fmi2Status (*fmi2SetIntegerTYPE)(fmi2Component, const fmi2ValueReference *, size_t,
                                         const fmi2Integer *);
typedef fmi2Status (*fmi2SetBooleanTYPE)(fmi2Component, const fmi2ValueReference *, size_t,
                                         const fmi2Boolean *);
typedef fmi2Status (*fmi2DoStepTYPE)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);

/* The FMI 3.0 declarations this master needs (fmi3PlatformTypes.h, fmi3FunctionTypes.h):
 * Co-Simulation only, with the same statuses as FMI 2.0 (no Pending). */
typedef void *fmi3Instance;
typedef uint32_t fmi3ValueReference;
typedef double fmi3Float64;
typedef int32_t fmi3Int32;
typedef bool fmi3Boolean;
typedef int fmi3Status; /* 0 OK, 1 Warning, 2 Discard, 3 Error, 4 Fatal */
typedef void (*fmi3LogMessageCallback)(void *, fmi3Status, const char *, const char *);
typedef void (*fmi3IntermediateUpdateCallback)(void *, fmi3Float64, fmi3Boolean, fmi3Boolean,
                                               fmi3Boolean, fmi3Boolean, fmi3Boolean *,
                                               fmi3Float64 *);
typedef fmi3Instance (*fmi3InstantiateCoSimulationTYPE)(
    const char *instanceName, const char *instantiationToken, const char *resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
    fmi3Boolean earlyReturnAllowed, const fmi3ValueReference *requiredIntermediateVariables,
    size_t nRequiredIntermediateVariables, void *instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3IntermediateUpdateCallback intermediateUpdate);
typedef fmi3Status (*fmi3EnterInitializationModeTYPE)(fmi3Instance, fmi3Boolean toleranceDefined,
                                                      fmi3Float64 tolerance, fmi3Float64 startTime,
                                                      fmi3Boolean stopTimeDefined,
                                                      fmi3Float64 stopTime);
typedef fmi3Status (*fmi3GetFloat64TYPE)(fmi3Instance, const fmi3ValueReference *, size_t,
                                         fmi3Float64 *, size_t nValues);
typedef fmi3Status (*fmi3SetFloat64TYPE)(fmi3Instance, const fmi3ValueReference *, size_t,
                                         const fmi3Float64 *, size_t nValues);
typedef fmi3Status (*fmi3SetInt32TYPE)(fmi3Instance, const fmi3ValueReference *, size_t,
                                       const fmi3Int32 *, size_t nValues);
typedef fmi3Status (*fmi3SetBooleanTYPE)(fmi3Instance, const fmi3ValueReference *, size_t,
                                         const fmi3Boolean *, size_t nValues);
typedef fmi3Status (*fmi3DoStepTYPE)(fmi3Instance, fmi3Float64 currentCommunicationPoint,
                                     fmi3Float64 communicationStepSize,
                                     fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                     fmi3Boolean *eventHandlingNeeded,
                                     fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn,
                                     fmi3Float64 *lastSuccessfulTime);

/* Same signature in both versions: fmi2EnterInitializationMode, fmi{2,3}ExitInitializationMode,
 * fmi{2,3}Terminate, and fmi{2,3}FreeInstance. */
typedef int (*SimpleTYPE)(void *);
typedef void (*FreeInstanceTYPE)(void *);

/* The calls of a closed loop by role, and each role's export in each version
 * (the two call tables side by side; NULL: no such call in that version). */
enum { INSTANTIATE, SETUP, ENTER_INIT, EXIT_INIT, GET_REAL, SET_REAL, SET_INTEGER, SET_BOOLEAN,
       DO_STEP, TERMINATE, FREE_INSTANCE, ROLES };
static const char *const NAMES[2][ROLES] = {
    {"fmi2Instantiate", "fmi2SetupExperiment", "fmi2EnterInitializationMode",
     "fmi2ExitInitializationMode", "fmi2GetReal", "fmi2SetReal", "fmi2SetInteger",
     "fmi2SetBoolean", "fmi2DoStep", "fmi2Terminate", "fmi2FreeInstance"},
    {"fmi3InstantiateCoSimulation", NULL, "fmi3EnterInitializationMode",
     "fmi3ExitInitializationMode", "fmi3GetFloat64", "fmi3SetFloat64", "fmi3SetInt32",
     "fmi3SetBoolean", "fmi3DoStep", "fmi3Terminate", "fmi3FreeInstance"},
};

typedef struct {
    lib_t lib;
    void *fn[ROLES];
    void *c; /* fmi2Component or fmi3Instance */
} Fmu;

/* 0: FMI 2.0, 1: FMI 3.0 (job line "fmi 2" or "fmi 3"), the row of NAMES */
static int v3;
#define CALL(f, role, TYPE) ((TYPE)(f)->fn[role])

#define MAXV 32
static char lib_path[2][4096], token[2][256];
static fmi2ValueReference c_in[MAXV], c_out[MAXV], p_in[MAXV], p_out[MAXV];
static size_t n_c_in, n_c_out, n_p_in, n_p_out;

static void die(const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    fputs("master: ", stderr);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
    exit(1);
}

static void logger2(void *env, const char *name, fmi2Status status, const char *category,
                    const char *message, ...) {
    (void)env;
    if (status >= 2) fprintf(stderr, "[%s %d %s] %s\n", name, status, category, message);
}

static void logger3(void *env, fmi3Status status, const char *category, const char *message) {
    if (status >= 2) fprintf(stderr, "[%s %d %s] %s\n", (const char *)env, status, category, message);
}

static const fmi2CallbackFunctions callbacks = {logger2, calloc, free, NULL, NULL};

static void *need(lib_t l, const char *s) {
    void *f = lib_sym(l, s);
    if (!f) die("missing export %s", s);
    return f;
}

/* `who` is "controller" or "plant", `role` names the call in the messages */
static void check(int s, const char *who, int role) {
    if (s > 1) die("%s %s returned status %d", who, NAMES[v3][role], s);
}

static const char *const WHO[2] = {"controller", "plant"};

static void load(Fmu *f, int which) {
    int r;
    memset(f, 0, sizeof *f);
    f->lib = lib_open(lib_path[which]);
    if (!f->lib) die("cannot load %s: %s", lib_path[which], lib_error());
    for (r = 0; r < ROLES; r++)
        if (NAMES[v3][r]) f->fn[r] = need(f->lib, NAMES[v3][r]);
    if (v3)
        f->c = CALL(f, INSTANTIATE, fmi3InstantiateCoSimulationTYPE)(
            WHO[which], token[which], NULL, false, false, false, false, NULL, 0,
            (void *)WHO[which], logger3, NULL);
    else
        f->c = CALL(f, INSTANTIATE, fmi2InstantiateTYPE)(WHO[which], 1, token[which], NULL,
                                                        &callbacks, 0, 0);
    if (!f->c) die("%s of %s failed", NAMES[v3][INSTANTIATE], lib_path[which]);
    /* no tolerance, start time 0, no stop time */
    if (v3) {
        check(CALL(f, ENTER_INIT, fmi3EnterInitializationModeTYPE)(f->c, false, 0.0, 0.0, false,
                                                                    0.0),
              WHO[which], ENTER_INIT);
    } else {
        check(CALL(f, SETUP, fmi2SetupExperimentTYPE)(f->c, 0, 0.0, 0.0, 0, 0.0), WHO[which],
              SETUP);
        check(CALL(f, ENTER_INIT, SimpleTYPE)(f->c), WHO[which], ENTER_INIT);
    }
}

static void unload(Fmu *f) {
    if (f->c) {
        CALL(f, TERMINATE, SimpleTYPE)(f->c);
        CALL(f, FREE_INSTANCE, FreeInstanceTYPE)(f->c);
    }
    if (f->lib && lib_close(f->lib)) die("cannot unload: %s", lib_error());
    memset(f, 0, sizeof *f);
}

static void exit_init(Fmu *f, int which) {
    check(CALL(f, EXIT_INIT, SimpleTYPE)(f->c), WHO[which], EXIT_INIT);
}

static void get_real(Fmu *f, int which, const fmi2ValueReference *vr, size_t n, double *x) {
    check(v3 ? CALL(f, GET_REAL, fmi3GetFloat64TYPE)(f->c, vr, n, x, n)
             : CALL(f, GET_REAL, fmi2GetRealTYPE)(f->c, vr, n, x),
          WHO[which], GET_REAL);
}

static void set_real(Fmu *f, int which, const fmi2ValueReference *vr, size_t n, const double *x) {
    check(v3 ? CALL(f, SET_REAL, fmi3SetFloat64TYPE)(f->c, vr, n, x, n)
             : CALL(f, SET_REAL, fmi2SetRealTYPE)(f->c, vr, n, x),
          WHO[which], SET_REAL);
}

/* One scalar parameter of type i (Integer / Int32) or b (Boolean) */
static void set_discrete(Fmu *f, int which, char type, fmi2ValueReference vr, long value) {
    int s;
    if (type == 'i') {
        fmi2Integer i2 = (fmi2Integer)value;
        fmi3Int32 i3 = (fmi3Int32)value;
        s = v3 ? CALL(f, SET_INTEGER, fmi3SetInt32TYPE)(f->c, &vr, 1, &i3, 1)
               : CALL(f, SET_INTEGER, fmi2SetIntegerTYPE)(f->c, &vr, 1, &i2);
        check(s, WHO[which], SET_INTEGER);
    } else {
        fmi2Boolean b2 = value != 0;
        fmi3Boolean b3 = value != 0;
        s = v3 ? CALL(f, SET_BOOLEAN, fmi3SetBooleanTYPE)(f->c, &vr, 1, &b3, 1)
               : CALL(f, SET_BOOLEAN, fmi2SetBooleanTYPE)(f->c, &vr, 1, &b2);
        check(s, WHO[which], SET_BOOLEAN);
    }
}

/* One communication step from t to t + h; FMI 3.0's out-flags must say the
 * step went all the way with nothing else to do. */
static void do_step(Fmu *f, int which, double t, double h) {
    fmi3Boolean event = false, terminate = false, early = false;
    fmi3Float64 last = 0.0;
    if (!v3) {
        check(CALL(f, DO_STEP, fmi2DoStepTYPE)(f->c, t, h, 1), WHO[which], DO_STEP);
        return;
    }
    check(CALL(f, DO_STEP, fmi3DoStepTYPE)(f->c, t, h, true, &event, &terminate, &early, &last),
          WHO[which], DO_STEP);
    if (event || terminate || early || last != t + h)
        die("%s fmi3DoStep(%.17g, %.17g): eventHandlingNeeded %d, terminateSimulation %d, "
            "earlyReturn %d, lastSuccessfulTime %.17g",
            WHO[which], t, h, event, terminate, early, last);
}

static double from_bits(const char *hex) {
    uint64_t b = strtoull(hex, NULL, 16);
    double x;
    memcpy(&x, &b, sizeof x);
    return x;
}

static void put_le(FILE *out, double x) {
    uint64_t b;
    unsigned char bytes[8];
    int i;
    memcpy(&b, &x, sizeof b);
    for (i = 0; i < 8; i++) bytes[i] = (unsigned char)(b >> (8 * i));
    if (fwrite(bytes, 1, 8, out) != 8) die("write failed");
}

static void closed_loop(Fmu *f, const char *name, const char *path, long steps, double h) {
    double x[MAXV], c[MAXV], zin[3];
    long k;
    FILE *out = fopen(path, "wb");
    if (!out) die("cannot write %s", path);
    if (n_c_in != 3 || n_p_in != 1 || n_c_out < 1 || n_p_out != 5) die("unexpected vrs lines");
    exit_init(&f[0], 0);
    exit_init(&f[1], 1);
    for (k = 0; k < steps; k++) {
        double t = (double)k * h; /* drift-free communication points */
        size_t i;
        get_real(&f[1], 1, p_out, n_p_out, x);
        zin[0] = x[3]; /* z_pos */
        zin[1] = x[4]; /* z_vel */
        zin[2] = x[2]; /* x_acc -> z_acc */
        set_real(&f[0], 0, c_in, 3, zin);
        do_step(&f[0], 0, t, h);
        get_real(&f[0], 0, c_out, n_c_out, c);
        set_real(&f[1], 1, p_in, 1, c);
        do_step(&f[1], 1, t, h);
        put_le(out, t);
        put_le(out, c[0]);
        for (i = 0; i < n_p_out; i++) put_le(out, x[i]);
        for (i = 1; i < n_c_out; i++) put_le(out, c[i]);
    }
    if (fclose(out)) die("cannot write %s", path);
    printf("%s: %ld steps (FMI %s)\n", name, steps, v3 ? "3.0" : "2.0");
}

static size_t read_vrs(char *rest, fmi2ValueReference *v) {
    char *end;
    size_t n = (size_t)strtoul(rest, &end, 10), i;
    if (n > MAXV) die("too many value references");
    for (i = 0; i < n; i++) v[i] = (fmi2ValueReference)strtoul(end, &end, 10);
    return n;
}

int main(int argc, char **argv) {
    char line[8192], name[256] = "", path[4096] = "";
    long steps = 0;
    double h = 0.0;
    Fmu f[2];
    int running = 0;
    FILE *job;
    memset(f, 0, sizeof f);
    if (argc != 2) die("usage: master JOBFILE");
    job = fopen(argv[1], "r");
    if (!job) die("cannot read %s", argv[1]);
    while (fgets(line, sizeof line, job)) {
        char a[64] = "", b[64] = "", hex[64] = "";
        int which;
        unsigned vr;
        line[strcspn(line, "\r\n")] = 0;
        if (!line[0]) continue;
        if (sscanf(line, "lib %63s %4095[^\n]", a, path) == 2) {
            which = a[0] == 'p';
            strcpy(lib_path[which], path);
        } else if (sscanf(line, "fmi %d", &which) == 1) {
            if (which != 2 && which != 3) die("bad job line: %s", line);
            if (running) die("fmi inside a run");
            v3 = which == 3;
        } else if (sscanf(line, "token %63s %255s", a, b) == 2) {
            strcpy(token[a[0] == 'p'], b);
        } else if (strncmp(line, "vrs c_in ", 9) == 0) {
            n_c_in = read_vrs(line + 9, c_in);
        } else if (strncmp(line, "vrs c_out ", 10) == 0) {
            n_c_out = read_vrs(line + 10, c_out);
        } else if (strncmp(line, "vrs p_in ", 9) == 0) {
            n_p_in = read_vrs(line + 9, p_in);
        } else if (strncmp(line, "vrs p_out ", 10) == 0) {
            n_p_out = read_vrs(line + 10, p_out);
        } else if (sscanf(line, "run %255s %4095s %ld %63s", name, path, &steps, hex) == 4) {
            h = from_bits(hex);
            if (running) die("run before go");
            load(&f[0], 0);
            load(&f[1], 1);
            running = 1;
        } else if (sscanf(line, "set %63s %63s %u %63s", a, b, &vr, hex) == 4) {
            which = a[0] == 'p';
            if (!running) die("set outside a run");
            if (b[0] == 'r') {
                double x = from_bits(hex);
                set_real(&f[which], which, &vr, 1, &x);
            } else {
                set_discrete(&f[which], which, b[0], vr, strtol(hex, NULL, 10));
            }
        } else if (strcmp(line, "go") == 0) {
            if (!running) die("go outside a run");
            closed_loop(f, name, path, steps, h);
            unload(&f[1]);
            unload(&f[0]);
            running = 0;
        } else if (sscanf(line, "cycles %ld", &steps) == 1) {
            long i, before = 0;
            for (i = 0; i < steps; i++) {
                load(&f[0], 0);
                exit_init(&f[0], 0);
                unload(&f[0]);
                if (i == steps / 10) before = memory_kb();
            }
            printf("cycles: %ld, memory growth after the first tenth: %ld kB\n", steps,
                   memory_kb() - before);
        } else {
            die("bad job line: %s", line);
        }
    }
    fclose(job);
    if (running) die("run without go");
    return 0;
}
