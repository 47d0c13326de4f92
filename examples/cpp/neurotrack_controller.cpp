// A C++ controller shaped like a ros2_control chainable controller (controller_interface::
// ChainableControllerInterface): on_configure, on_activate, update(time, period), reading the
// x, y, theta state interfaces and writing the linear/angular velocity references that
// diff_drive_controller takes. It mirrors that interface without ROS headers (ROS 2 cannot be
// installed on the machines that build this repository): the interfaces are plain doubles
// here, the return codes a small enum like controller_interface::return_type. Underneath is the
// C ABI of neurotrack: the scenario's reference and the control loop of one of its controllers.
//
// main() drives it as a controller manager would, at 100 Hz against a simulated unicycle
// integrated at 1 kHz, and fails (exit 1) when it does not track.
//
// Build and run: see examples/c/README.md (bash scripts/capi.sh, then c++ with pkg-config).
#include <cmath>
#include <cstdio>
#include <string>

#include "neurotrack.h"

namespace neurotrack_ros2 {

// controller_interface::return_type and CallbackReturn, reduced to what is used.
enum class return_type { OK, ERROR };

class NeurotrackController {
  public:
    ~NeurotrackController() {
        nt_control_loop_free(loop_);
        nt_scenario_free(scn_);
    }

    // on_configure: the parameters (preset, controller, period) become a scenario and a loop.
    return_type on_configure(const std::string &preset, const std::string &controller,
                             double period) {
        if (nt_scenario_preset(preset.c_str(), &scn_) != NT_STATUS_OK) return error("preset");
        if (nt_control_loop_new(scn_, controller.c_str(), period, &loop_) != NT_STATUS_OK)
            return error("controller");
        return return_type::OK;
    }

    // on_activate: a fresh loop, the time origin at the first update.
    return_type on_activate() {
        if (nt_control_loop_reset(loop_) != NT_STATUS_OK) return error("reset");
        t0_ = NAN;
        theta_d_ = NAN;
        return return_type::OK;
    }

    // The state interfaces the controller reads (odometry: x, y, theta) and the reference
    // interfaces it writes (diff_drive_controller's linear/velocity, angular/velocity).
    double state_x = 0.0, state_y = 0.0, state_theta = 0.0;
    double reference_linear_velocity = 0.0, reference_angular_velocity = 0.0;

    // update(time, period): one sample of the controller.
    return_type update(double time, double /* period */) {
        if (std::isnan(t0_)) t0_ = time;
        double t = time - t0_;
        nt_reference r;
        if (nt_scenario_reference(scn_, t, NAN, &r) != NT_STATUS_OK) return error("reference");
        // Keep theta_d continuous (the tangent angle comes in (-pi, pi]).
        if (!std::isnan(theta_d_)) {
            double d = r.theta_d - theta_d_;
            d -= 2.0 * kPi * std::floor((d + kPi) / (2.0 * kPi));
            r.theta_d = theta_d_ + d;
        }
        theta_d_ = r.theta_d;
        nt_pose pose{state_x, state_y, state_theta};
        nt_command u;
        if (nt_control_loop_update(loop_, t, pose, r, &u) != NT_STATUS_OK) return error("update");
        reference_linear_velocity = u.v;
        reference_angular_velocity = u.omega;
        last_ref_ = r;
        return return_type::OK;
    }

    nt_reference last_reference() const { return last_ref_; }
    nt_pose initial_pose() const {
        nt_pose p{};
        nt_scenario_initial_pose(scn_, &p);
        return p;
    }

  private:
    static constexpr double kPi = 3.14159265358979323846;
    return_type error(const char *what) {
        char msg[512];
        nt_last_error(msg, sizeof msg);
        std::fprintf(stderr, "neurotrack controller: %s: %s\n", what, msg);
        return return_type::ERROR;
    }
    nt_scenario *scn_ = nullptr;
    nt_control_loop *loop_ = nullptr;
    double t0_ = NAN, theta_d_ = NAN;
    nt_reference last_ref_{};
};

}  // namespace neurotrack_ros2

int main() {
    using neurotrack_ros2::return_type;
    const double period = 0.01, dt = 0.001;  // 100 Hz controller, 1 kHz plant
    neurotrack_ros2::NeurotrackController ctl;
    if (ctl.on_configure("paper", "dnn-ism-bl", period) != return_type::OK) return 1;
    if (ctl.on_activate() != return_type::OK) return 1;
    nt_pose q = ctl.initial_pose();
    double sum_sq = 0.0;
    int n = 0;
    for (int k = 0; k < 20000; k++) {
        double t = k * dt;
        if (k % 10 == 0) {
            ctl.state_x = q.x;
            ctl.state_y = q.y;
            ctl.state_theta = q.theta;
            if (ctl.update(t, period) != return_type::OK) return 1;
            if (t >= 10.0) {
                nt_reference r = ctl.last_reference();
                double ex = r.x_d - q.x, ey = r.y_d - q.y, et = r.theta_d - q.theta;
                sum_sq += ex * ex + ey * ey + et * et;
                n++;
            }
        }
        // The wheels: the held command, the unicycle (1) by Euler at 1 kHz.
        double v = ctl.reference_linear_velocity, w = ctl.reference_angular_velocity;
        q.x += dt * v * std::cos(q.theta);
        q.y += dt * v * std::sin(q.theta);
        q.theta += dt * w;
    }
    double rms = std::sqrt(sum_sq / n);
    std::printf("dnn-ism-bl at 100 Hz in a ros2_control-shaped controller: rms |e| over [10, 20] s = %.3e\n", rms);
    return rms < 0.05 ? 0 : 1;
}
