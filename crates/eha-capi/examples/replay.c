/* The controller-filter of the C library on recorded measurements.
 *
 *   replay INPUTS.bin OUTPUTS.bin [r:NAME=VALUE | i:NAME=VALUE | b:NAME=true|false] ...
 *
 * INPUTS.bin: one row per sample of three doubles, z_pos, z_vel, z_acc (a
 * NaN measurement is missing); OUTPUTS.bin receives one row per sample of
 * twelve doubles: u, xhat_pos, xhat_vel, xhat_acc, ref_pos, ref_vel,
 * ref_acc, s, k_pos, k_vel, k_acc, fault. The parameters are the controller
 * FMU's, by name, typed Real (r:), Integer (i:) or Boolean (b:).
 *
 * Then the state saved at the middle sample is restored into a second
 * controller, which replays the second half: its outputs must equal the
 * first controller's, bit for bit (exit status 3 otherwise).
 *
 * Build: cc -I crates/eha-capi/include replay.c target/release/libeha_controller.a -lm -lpthread -ldl
 */
#include "eha_controller.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define COLUMNS 12

static void row_of(const EhaOutputs *o, double *r) {
    double v[COLUMNS] = {o->u,       o->xhat_pos, o->xhat_vel, o->xhat_acc, o->ref_pos, o->ref_vel,
                         o->ref_acc, o->s,        o->k_pos,    o->k_vel,    o->k_acc,   (double)o->fault};
    memcpy(r, v, sizeof v);
}

static int configure(EhaConfig *cfg, const char *arg, char *err, size_t len) {
    char name[128];
    const char *eq = strchr(arg, '=');
    if (strlen(arg) < 3 || arg[1] != ':' || !eq || (size_t)(eq - arg - 2) >= sizeof name) {
        snprintf(err, len, "'%s': not r:NAME=VALUE, i:NAME=VALUE or b:NAME=true|false", arg);
        return -1;
    }
    memcpy(name, arg + 2, (size_t)(eq - arg - 2));
    name[eq - arg - 2] = 0;
    const char *value = eq + 1;
    EhaStatus s;
    switch (arg[0]) {
    case 'r': s = eha_config_set_real(cfg, name, strtod(value, NULL), err, len); break;
    case 'i': s = eha_config_set_integer(cfg, name, (int32_t)strtol(value, NULL, 10), err, len); break;
    case 'b': s = eha_config_set_boolean(cfg, name, strcmp(value, "true") == 0, err, len); break;
    default: snprintf(err, len, "'%s': type %c is not r, i or b", arg, arg[0]); return -1;
    }
    return s == EHA_STATUS_OK ? 0 : -1;
}

int main(int argc, char **argv) {
    char err[512] = "";
    if (argc < 3) {
        fprintf(stderr, "usage: %s INPUTS.bin OUTPUTS.bin [r:|i:|b:NAME=VALUE ...]\n", argv[0]);
        return 2;
    }
    FILE *in = fopen(argv[1], "rb");
    if (!in) { perror(argv[1]); return 2; }
    fseek(in, 0, SEEK_END);
    long bytes = ftell(in);
    fseek(in, 0, SEEK_SET);
    size_t n = (size_t)bytes / (3 * sizeof(double));
    double *z = malloc(n * 3 * sizeof(double));
    double *out = malloc(n * COLUMNS * sizeof(double));
    if (!z || !out || fread(z, sizeof(double), 3 * n, in) != 3 * n) { fprintf(stderr, "cannot read %s\n", argv[1]); return 2; }
    fclose(in);

    EhaConfig *cfg = eha_config_new();
    for (int a = 3; a < argc; a++)
        if (configure(cfg, argv[a], err, sizeof err) != 0) { fprintf(stderr, "error: %s\n", err); return 1; }
    EhaController *c = eha_controller_new(cfg, err, sizeof err);
    if (!c) { fprintf(stderr, "error: %s\n", err); return 1; }

    size_t half = n / 2;
    uint8_t *saved = NULL;
    size_t saved_len = 0;
    for (size_t k = 0; k < n; k++) {
        if (k == half) {
            size_t size = eha_controller_state_size(c);
            saved = malloc(size);
            if (!saved || eha_controller_save(c, saved, size, &saved_len, err, sizeof err) != EHA_STATUS_OK) {
                fprintf(stderr, "error: save: %s\n", err);
                return 1;
            }
        }
        EhaInputs i = {.z_pos = z[3 * k], .z_vel = z[3 * k + 1], .z_acc = z[3 * k + 2],
                       .z_pos_valid = !isnan(z[3 * k]), .z_vel_valid = !isnan(z[3 * k + 1])};
        EhaOutputs o;
        if (eha_controller_step(c, &i, &o, err, sizeof err) == EHA_STATUS_ERROR) {
            fprintf(stderr, "error: sample %zu: %s\n", k, err);
            return 1;
        }
        row_of(&o, out + COLUMNS * k);
    }

    /* a second controller, restored to the middle, replays the second half */
    EhaController *twin = eha_controller_new(cfg, err, sizeof err);
    if (!twin || eha_controller_restore(twin, saved, saved_len, err, sizeof err) != EHA_STATUS_OK) {
        fprintf(stderr, "error: restore: %s\n", err);
        return 1;
    }
    for (size_t k = half; k < n; k++) {
        EhaInputs i = {.z_pos = z[3 * k], .z_vel = z[3 * k + 1], .z_acc = z[3 * k + 2],
                       .z_pos_valid = !isnan(z[3 * k]), .z_vel_valid = !isnan(z[3 * k + 1])};
        EhaOutputs o;
        double r[COLUMNS];
        eha_controller_step(twin, &i, &o, err, sizeof err);
        row_of(&o, r);
        if (memcmp(r, out + COLUMNS * k, sizeof r) != 0) {
            fprintf(stderr, "restored controller differs at sample %zu\n", k);
            return 3;
        }
    }

    FILE *f = fopen(argv[2], "wb");
    if (!f || fwrite(out, sizeof(double), COLUMNS * n, f) != COLUMNS * n) { perror(argv[2]); return 2; }
    fclose(f);
    printf("%zu samples; state of %zu bytes restored at sample %zu: second half equal\n", n, saved_len, half);
    eha_controller_free(twin);
    eha_controller_free(c);
    eha_config_free(cfg);
    free(saved);
    free(z);
    free(out);
    return 0;
}
