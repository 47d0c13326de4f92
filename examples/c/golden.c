/*
 * The golden traces from C and C++ (the file compiles as both): feed the poses of a `neurotrack
 * run` (its timeseries.csv) to the C ABI's control loop and print the FNV-1a 64 digest of the
 * commands, which must equal the `loop_digest` of crates/neurotrack/tests/golden/traces.json
 * (.ci/capi.sh checks every trace, built both ways):
 *
 *   neurotrack run --preset paper --controller dnn-ism --duration 2.0 --out out/g
 *   ./golden paper dnn-ism 0.001 out/g/timeseries.csv
 *
 * The digest: FNV-1a 64 over the 8 little-endian bytes of v then omega, step by step.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "neurotrack.h"

static uint64_t fnv(uint64_t h, double x) {
    uint64_t bits;
    memcpy(&bits, &x, sizeof bits);
    for (int i = 0; i < 8; i++) {
        h ^= (bits >> (8 * i)) & 0xffu;
        h *= 0x100000001b3ull;
    }
    return h;
}

/* The index of column `name` in the header line `line` (comma separated), or -1. */
static int column(const char *line, const char *name) {
    int k = 0;
    size_t n = strlen(name);
    for (const char *p = line;; k++) {
        const char *end = strpbrk(p, ",\r\n");
        size_t len = end ? (size_t)(end - p) : strlen(p);
        if (len == n && strncmp(p, name, n) == 0) return k;
        if (!end || *end != ',') return -1;
        p = end + 1;
    }
}

static int fail(const char *what) {
    char msg[512];
    nt_last_error(msg, sizeof msg);
    fprintf(stderr, "golden: %s: %s\n", what, msg);
    return 1;
}

int main(int argc, char **argv) {
    if (argc != 5) {
        fprintf(stderr, "usage: golden PRESET CONTROLLER DT TIMESERIES.csv\n");
        return 2;
    }
    FILE *f = fopen(argv[4], "r");
    if (!f) {
        perror(argv[4]);
        return 2;
    }
    static char line[1 << 16];
    if (!fgets(line, sizeof line, f)) return 2;
    const char *names[5] = {"t", "x", "y", "theta", "theta_d"};
    int col[5];
    for (int j = 0; j < 5; j++) {
        col[j] = column(line, names[j]);
        if (col[j] < 0) {
            fprintf(stderr, "golden: no column %s\n", names[j]);
            return 2;
        }
    }
    nt_scenario *scn = NULL;
    nt_control_loop *lp = NULL;
    if (nt_scenario_preset(argv[1], &scn) != NT_STATUS_OK) return fail("scenario");
    if (nt_control_loop_new(scn, argv[2], strtod(argv[3], NULL), &lp) != NT_STATUS_OK)
        return fail("control loop");
    uint64_t h = 0xcbf29ce484222325ull;
    long steps = 0;
    while (fgets(line, sizeof line, f)) {
        double v[5];
        int k = 0;
        char *p = line;
        for (int c = 0; p && *p && *p != '\n'; c++) {
            for (int j = 0; j < 5; j++)
                if (col[j] == c) v[j] = strtod(p, NULL), k++;
            p = strchr(p, ',');
            if (p) p++;
        }
        if (k != 5) {
            fprintf(stderr, "golden: a row lacks a column\n");
            return 2;
        }
        nt_reference r;
        nt_pose pose = {v[1], v[2], v[3]};
        nt_command u;
        if (nt_scenario_reference(scn, v[0], v[4], &r) != NT_STATUS_OK) return fail("reference");
        if (nt_control_loop_update(lp, v[0], pose, r, &u) != NT_STATUS_OK) return fail("update");
        h = fnv(fnv(h, u.v), u.omega);
        steps++;
    }
    fclose(f);
    nt_control_loop_free(lp);
    nt_scenario_free(scn);
    printf("%016llx %ld\n", (unsigned long long)h, steps);
    return 0;
}
