/*
 * The paper's controllers in a C program's own loop: the paper preset's reference and the
 * control loop of c30 and of dnn-ism from libneurotrack, against this program's own RK4
 * unicycle (eq. (1) without disturbances), 20 s at 1 kHz. It prints the RMS of |e| over the
 * last 10 s and fails (exit 1) when a controller does not track or a call fails.
 *
 * Build and run: see examples/c/README.md (bash scripts/capi.sh, then cc with pkg-config).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "neurotrack.h"


static int fail(const char *what, nt_status s) {
    char msg[512];
    nt_last_error(msg, sizeof msg);
    fprintf(stderr, "%s failed (status %d): %s\n", what, (int)s, msg);
    return 1;
}

/* The unicycle (1): x' = v cos(theta), y' = v sin(theta), theta' = omega. */
static void rate(const double q[3], nt_command u, double out[3]) {
    out[0] = u.v * cos(q[2]);
    out[1] = u.v * sin(q[2]);
    out[2] = u.omega;
}

static void rk4(double q[3], nt_command u, double h) {
    double k1[3], k2[3], k3[3], k4[3], s[3];
    rate(q, u, k1);
    for (int i = 0; i < 3; i++) s[i] = q[i] + 0.5 * h * k1[i];
    rate(s, u, k2);
    for (int i = 0; i < 3; i++) s[i] = q[i] + 0.5 * h * k2[i];
    rate(s, u, k3);
    for (int i = 0; i < 3; i++) s[i] = q[i] + h * k3[i];
    rate(s, u, k4);
    for (int i = 0; i < 3; i++) q[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
}

static int track(const nt_scenario *scn, const char *controller, double *rms_out) {
    const double dt = 1e-3;
    const int steps = 20000;
    nt_control_loop *lp = NULL;
    nt_status s = nt_control_loop_new(scn, controller, dt, &lp);
    if (s != NT_STATUS_OK) return fail("nt_control_loop_new", s);
    nt_pose p0;
    nt_scenario_initial_pose(scn, &p0);
    double q[3] = {p0.x, p0.y, p0.theta};
    double sum_sq = 0.0;
    int n = 0;
    for (int k = 0; k <= steps; k++) {
        double t = k * dt;
        nt_reference r;
        /* theta_d NaN: the reference's own continuous heading (eq. (3)). */
        s = nt_scenario_reference(scn, t, NAN, &r);
        if (s != NT_STATUS_OK) return fail("nt_scenario_reference", s);
        nt_pose pose = {q[0], q[1], q[2]};
        nt_command u;
        s = nt_control_loop_update(lp, t, pose, r, &u);
        if (s != NT_STATUS_OK) return fail("nt_control_loop_update", s);
        if (t >= 10.0) {
            double ex = r.x_d - q[0], ey = r.y_d - q[1], eth = r.theta_d - q[2];
            sum_sq += ex * ex + ey * ey + eth * eth;
            n++;
        }
        rk4(q, u, dt);
    }
    nt_control_loop_free(lp);
    *rms_out = sqrt(sum_sq / n);
    return 0;
}

int main(void) {
    printf("neurotrack %s\n", nt_version());
    nt_scenario *scn = NULL;
    nt_status s = nt_scenario_preset("paper", &scn);
    if (s != NT_STATUS_OK) return fail("nt_scenario_preset", s);
    const char *controllers[] = {"c30", "dnn-ism"};
    int bad = 0;
    for (int i = 0; i < 2; i++) {
        double rms = 0.0;
        if (track(scn, controllers[i], &rms)) return 1;
        int ok = rms < 0.05;
        printf("%-8s rms |e| over [10, 20] s = %.3e  %s\n", controllers[i], rms, ok ? "tracks" : "DOES NOT TRACK");
        bad |= !ok;
    }
    /* Errors are codes with a message: an unknown controller names the known ones. */
    nt_control_loop *none = NULL;
    s = nt_control_loop_new(scn, "lqr", 1e-3, &none);
    char msg[512];
    nt_last_error(msg, sizeof msg);
    printf("unknown controller: status %d, \"%.60s...\"\n", (int)s, msg);
    bad |= s != NT_STATUS_CONFIG || none != NULL;
    nt_scenario_free(scn);
    return bad;
}
