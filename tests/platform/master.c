/*
 * A minimal FMI 2.0 Co-Simulation master in portable C, compiled for every
 * platform the FMUs carry (native gcc, x86_64-w64-mingw32-gcc for Wine,
 * aarch64-linux-gnu-gcc for qemu-user), so that each platform's binary is
 * driven by the same code.
 *
 *   master JOBFILE
 *
 * The job file (written by tests/platform.rs) is a list of lines:
 *
 *   lib c PATH            the controller's binary (binaries/<platform>/EhaController.*)
 *   lib p PATH            the plant's binary
 *   guid c GUID           guid of each modelDescription.xml
 *   guid p GUID
 *   vrs c_in N vr...      controller inputs z_pos, z_vel, z_acc
 *   vrs c_out N vr...     controller outputs u, xhat_*, ref_*, s, k_*
 *   vrs p_in N vr...      plant input u
 *   vrs p_out N vr...     plant outputs x_pos, x_vel, x_acc, z_pos, z_vel
 *   run NAME OUTFILE STEPS HBITS     start a closed loop (h as 16 hex digits of its bits)
 *   set c|p r|i|b VR VALUE           a parameter (r: 16 hex digits of the f64 bits)
 *   go                               simulate STEPS steps, write OUTFILE
 *   cycles N                         N load / instantiate / free / unload cycles
 *
 * A closed loop is the Gauss-Seidel order of the native loop (plant outputs
 * -> controller doStep -> plant doStep, h = Ts, t = k h): each row of
 * OUTFILE is t, u, x_pos, x_vel, x_acc, z_pos, z_vel, xhat_*, ref_*, s, k_*
 * as little-endian IEEE doubles, so files from different platforms compare
 * byte for byte. Exit code 0 on success; any FMI status other than fmi2OK
 * or fmi2Warning ends the run with a message on stderr and exit code 1.
 */
#include <stdarg.h>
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

/* The FMI 2.0 types this master needs (fmi2TypesPlatform.h, fmi2FunctionTypes.h). */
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

typedef fmi2Component (*Instantiate)(const char *, int, const char *, const char *,
                                     const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean);
typedef void (*FreeInstance)(fmi2Component);
typedef fmi2Status (*SetupExperiment)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean,
                                      fmi2Real);
typedef fmi2Status (*Simple)(fmi2Component);
typedef fmi2Status (*GetReal)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Real *);
typedef fmi2Status (*SetReal)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Real *);
typedef fmi2Status (*SetInteger)(fmi2Component, const fmi2ValueReference *, size_t,
                                 const fmi2Integer *);
typedef fmi2Status (*SetBoolean)(fmi2Component, const fmi2ValueReference *, size_t,
                                 const fmi2Boolean *);
typedef fmi2Status (*DoStep)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);

typedef struct {
    lib_t lib;
    Instantiate instantiate;
    FreeInstance free_instance;
    SetupExperiment setup;
    Simple enter_init, exit_init, terminate;
    GetReal get_real;
    SetReal set_real;
    SetInteger set_integer;
    SetBoolean set_boolean;
    DoStep do_step;
    fmi2Component c;
} Fmu;

#define MAXV 32
static char lib_path[2][4096], guid[2][256];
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

static void logger(void *env, const char *name, fmi2Status status, const char *category,
                   const char *message, ...) {
    (void)env;
    if (status >= 2) fprintf(stderr, "[%s %d %s] %s\n", name, status, category, message);
}

static const fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};

static void *need(lib_t l, const char *s) {
    void *f = lib_sym(l, s);
    if (!f) die("missing export %s", s);
    return f;
}

static void check(fmi2Status s, const char *what) {
    if (s > 1) die("%s returned status %d", what, s);
}

static void load(Fmu *f, int which) {
    memset(f, 0, sizeof *f);
    f->lib = lib_open(lib_path[which]);
    if (!f->lib) die("cannot load %s: %s", lib_path[which], lib_error());
    f->instantiate = (Instantiate)need(f->lib, "fmi2Instantiate");
    f->free_instance = (FreeInstance)need(f->lib, "fmi2FreeInstance");
    f->setup = (SetupExperiment)need(f->lib, "fmi2SetupExperiment");
    f->enter_init = (Simple)need(f->lib, "fmi2EnterInitializationMode");
    f->exit_init = (Simple)need(f->lib, "fmi2ExitInitializationMode");
    f->terminate = (Simple)need(f->lib, "fmi2Terminate");
    f->get_real = (GetReal)need(f->lib, "fmi2GetReal");
    f->set_real = (SetReal)need(f->lib, "fmi2SetReal");
    f->set_integer = (SetInteger)need(f->lib, "fmi2SetInteger");
    f->set_boolean = (SetBoolean)need(f->lib, "fmi2SetBoolean");
    f->do_step = (DoStep)need(f->lib, "fmi2DoStep");
    f->c = f->instantiate(which ? "plant" : "controller", 1, guid[which], NULL, &callbacks, 0, 0);
    if (!f->c) die("fmi2Instantiate of %s failed", lib_path[which]);
    check(f->setup(f->c, 0, 0.0, 0.0, 0, 0.0), "fmi2SetupExperiment");
    check(f->enter_init(f->c), "fmi2EnterInitializationMode");
}

static void unload(Fmu *f) {
    if (f->c) {
        f->terminate(f->c);
        f->free_instance(f->c);
    }
    if (f->lib && lib_close(f->lib)) die("cannot unload: %s", lib_error());
    memset(f, 0, sizeof *f);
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
    fmi2Real x[MAXV], c[MAXV], zin[3];
    long k;
    FILE *out = fopen(path, "wb");
    if (!out) die("cannot write %s", path);
    if (n_c_in != 3 || n_p_in != 1 || n_c_out < 1 || n_p_out != 5) die("unexpected vrs lines");
    check(f[0].exit_init(f[0].c), "controller fmi2ExitInitializationMode");
    check(f[1].exit_init(f[1].c), "plant fmi2ExitInitializationMode");
    for (k = 0; k < steps; k++) {
        double t = (double)k * h; /* drift-free communication points */
        size_t i;
        check(f[1].get_real(f[1].c, p_out, n_p_out, x), "plant fmi2GetReal");
        zin[0] = x[3]; /* z_pos */
        zin[1] = x[4]; /* z_vel */
        zin[2] = x[2]; /* x_acc -> z_acc */
        check(f[0].set_real(f[0].c, c_in, 3, zin), "controller fmi2SetReal");
        check(f[0].do_step(f[0].c, t, h, 1), "controller fmi2DoStep");
        check(f[0].get_real(f[0].c, c_out, n_c_out, c), "controller fmi2GetReal");
        check(f[1].set_real(f[1].c, p_in, 1, c), "plant fmi2SetReal");
        check(f[1].do_step(f[1].c, t, h, 1), "plant fmi2DoStep");
        put_le(out, t);
        put_le(out, c[0]);
        for (i = 0; i < n_p_out; i++) put_le(out, x[i]);
        for (i = 1; i < n_c_out; i++) put_le(out, c[i]);
    }
    if (fclose(out)) die("cannot write %s", path);
    printf("%s: %ld steps\n", name, steps);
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
        } else if (sscanf(line, "guid %63s %255s", a, b) == 2) {
            strcpy(guid[a[0] == 'p'], b);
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
            fmi2Component c;
            which = a[0] == 'p';
            if (!running) die("set outside a run");
            c = f[which].c;
            if (b[0] == 'r') {
                fmi2Real x = from_bits(hex);
                check(f[which].set_real(c, &vr, 1, &x), line);
            } else if (b[0] == 'i') {
                fmi2Integer x = (fmi2Integer)strtol(hex, NULL, 10);
                check(f[which].set_integer(c, &vr, 1, &x), line);
            } else {
                fmi2Boolean x = (fmi2Boolean)strtol(hex, NULL, 10);
                check(f[which].set_boolean(c, &vr, 1, &x), line);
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
                check(f[0].exit_init(f[0].c), "fmi2ExitInitializationMode");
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
