/*
 * neurotrack: the plugin interface, version 1 (written by hand; the loader is
 * crates/neurotrack/src/plugin.rs). A plugin is a shared library that exports
 *
 *     const nt_plugin_v1 *neurotrack_plugin_v1(void);
 *
 * returning a static table. `neurotrack run|compare --plugin PATH.so` loads it and runs its
 * controller as any other, under its `name`, on every scenario and in every report.
 *
 * - abi_version must be NT_PLUGIN_ABI_VERSION (1); any other is refused before anything runs.
 * - create(toml, len): a controller for the scenario given as TOML text (not NUL-terminated, len
 *   bytes; the scenario's full table as `neurotrack presets --show` prints it); NULL refuses the
 *   scenario. Called once per run.
 * - update(self, t, pose, ref, cmd): the command at t for the measured pose (x, y, theta) and
 *   the reference sample (x_d, y_d, theta_d, v_d, omega_d); writes cmd (v, omega) and returns 0,
 *   or non-zero for a failure, which stops the run (status diverged).
 * - destroy(self): frees what create made. Called once per run, also after a failure.
 *
 * The plugin runs inside neurotrack's process: a plugin that crashes (a segfault, an abort)
 * ends the whole process, and one that never returns hangs it. One instance is used by one
 * thread at a time, but different instances may run in different threads at once (compare runs
 * its controllers in parallel): create must not share mutable state between instances.
 */
#ifndef NEUROTRACK_PLUGIN_H
#define NEUROTRACK_PLUGIN_H

#include <stddef.h>
#include <stdint.h>

#define NT_PLUGIN_ABI_VERSION 1u

typedef struct nt_plugin_v1 {
    uint32_t abi_version;
    const char *name;
    void *(*create)(const char *scenario_toml, size_t len);
    int (*update)(void *self, double t, const double pose[3], const double ref[5], double cmd[2]);
    void (*destroy)(void *self);
} nt_plugin_v1;

#endif
