/*
 * A controller written in C as a neurotrack plugin: Kanayama's 1990 law with the library's
 * default gains, under the name `c-kanayama`. Build it as a shared library and give it to
 * `run`, `compare`:
 *
 *   cc -std=c11 -shared -fPIC -Icrates/neurotrack-capi/include examples/c/plugin.c -o plugin.so -lm
 *   neurotrack compare --preset paper --controllers kanayama --plugin ./plugin.so --out out/plugin
 *
 * (-DWRONG_ABI builds it with ABI version 99, which neurotrack refuses; -DFAIL_AFTER=T makes its
 * update fail after t = T s, which stops the run.)
 */
#include <math.h>
#include <stdlib.h>

#include "neurotrack_plugin.h"

typedef struct {
    double kx, ky, ktheta;
} kanayama;

static void *create(const char *toml, size_t len) {
    (void)toml;
    (void)len;
    kanayama *k = malloc(sizeof *k);
    if (k) {
        k->kx = 4.0;
        k->ky = 16.0;
        k->ktheta = 8.0;
    }
    return k;
}

static int update(void *self, double t, const double pose[3], const double ref[5], double cmd[2]) {
#ifdef FAIL_AFTER
    if (t > FAIL_AFTER) return 7;
#else
    (void)t;
#endif
    const kanayama *k = self;
    double c = cos(pose[2]), s = sin(pose[2]);
    double e1 = ref[2] - pose[2];
    double e2 = c * (ref[0] - pose[0]) + s * (ref[1] - pose[1]);
    double e3 = c * (ref[1] - pose[1]) - s * (ref[0] - pose[0]);
    cmd[0] = ref[3] * cos(e1) + k->kx * e2;
    cmd[1] = ref[4] + ref[3] * (k->ky * e3 + k->ktheta * sin(e1));
    return 0;
}

static void destroy(void *self) { free(self); }

#ifdef WRONG_ABI
#define ABI 99u
#else
#define ABI NT_PLUGIN_ABI_VERSION
#endif

static const nt_plugin_v1 PLUGIN = {ABI, "c-kanayama", create, update, destroy};

const nt_plugin_v1 *neurotrack_plugin_v1(void) { return &PLUGIN; }
