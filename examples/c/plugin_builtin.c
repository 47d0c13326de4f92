/*
 * A built-in controller of libneurotrack wrapped as a neurotrack plugin: the conformance check
 * of the plugin path. Its update is the C ABI's control loop of controller CONTROLLER (default
 * "c30") on the scenario neurotrack hands to `create`, so `neurotrack run --plugin` with it
 * reproduces the built-in's golden trace bit for bit (.ci/capi.sh checks it):
 *
 *   cc -std=c11 -shared -fPIC -Icrates/neurotrack-capi/include examples/c/plugin_builtin.c \
 *      -o plugin_c30.so -Ltarget/capi/lib -lneurotrack
 *
 * DT is the loop's period (default 0.001 s, the presets' step).
 */
#include <stdlib.h>

#include "neurotrack.h"
#include "neurotrack_plugin.h"

#ifndef CONTROLLER
#define CONTROLLER "c30"
#endif
#ifndef DT
#define DT 0.001
#endif

typedef struct {
    nt_scenario *scn;
    nt_control_loop *lp;
} wrapped;

static void destroy(void *self) {
    wrapped *w = self;
    if (!w) return;
    nt_control_loop_free(w->lp);
    nt_scenario_free(w->scn);
    free(w);
}

static void *create(const char *toml, size_t len) {
    wrapped *w = calloc(1, sizeof *w);
    if (!w) return NULL;
    if (nt_scenario_from_toml(toml, len, &w->scn) != NT_STATUS_OK ||
        nt_control_loop_new(w->scn, CONTROLLER, DT, &w->lp) != NT_STATUS_OK) {
        destroy(w);
        return NULL;
    }
    return w;
}

static int update(void *self, double t, const double pose[3], const double ref[5], double cmd[2]) {
    wrapped *w = self;
    nt_pose p = {pose[0], pose[1], pose[2]};
    nt_reference r = {ref[0], ref[1], ref[2], ref[3], ref[4]};
    nt_command u;
    nt_status s = nt_control_loop_update(w->lp, t, p, r, &u);
    if (s != NT_STATUS_OK) return (int)s;
    cmd[0] = u.v;
    cmd[1] = u.omega;
    return 0;
}

static const nt_plugin_v1 PLUGIN = {NT_PLUGIN_ABI_VERSION, "c-wrapped-" CONTROLLER, create, update,
                                    destroy};

const nt_plugin_v1 *neurotrack_plugin_v1(void) { return &PLUGIN; }
