//! The closed loop over lanes: [`Simulator`](crate::Simulator)'s sample, RK4 step and stop rules,
//! with every lane's stop recorded as the scalar run would report it.

use super::{Real, MAX_LANES};
use crate::controllers::Fault;
use crate::controllers::{LaneContext, LaneController, LaneFaults};
use crate::disturbance::{Disturbance, MAX_SINES};
use crate::error::{path_errors_lanes, tracking_error_lanes as tracking_error};
use crate::identifier::BarrierCrossed;
use crate::math::{sin_cos, Mask};
use crate::metrics::{Metrics, MetricsAccumulator};
use crate::ode::{rk4_step_lanes, LaneState, Stage};
use crate::plant::{unicycle_rate_lanes as unicycle_rate, LaneInput, LanePose};
use crate::reference::{sample, Path, RefSample};
use crate::requirements::{Requirements, RequirementsAccumulator, RequirementsOutcome};
use crate::robot::{limit_command, quantise_pose, InFlight, Robot, StatesInput};
use crate::sim::{
    divergence_bound, reference_finite, MeasurementNoise, Quantity, SimConfig, SimFault, StopReason,
};
use nalgebra::{Vector2, Vector3, Vector4};

/// [`SimConfig`] over lanes: one step `dt` for all, the rest per lane (built by
/// [`LaneConfig::gather`] only, so that its shared terms always match its lanes).
#[derive(Clone, Copy, Debug)]
pub struct LaneConfig<T> {
    /// Step (and control period), s: the same for every lane.
    dt: f64,
    /// Initial pose per lane.
    pose0: LanePose<T>,
    /// `d1` of each lane (the first `T::LANES` are used).
    d1: [Disturbance; MAX_LANES],
    /// `d2` of each lane.
    d2: [Disturbance; MAX_LANES],
    /// Saturation `(v_max, omega_max)` per lane, for all lanes or none.
    saturation: Option<(T, T)>,
    /// Measurement noise of each lane, for all lanes or none.
    noise: Option<[MeasurementNoise; MAX_LANES]>,
    /// `d1`, `d2` as lanes when their sinusoids share frequencies and phases.
    shared: [SharedSines<T>; 2],
    /// The robot layer, the same for every lane.
    robot: Option<Robot>,
}

/// A disturbance channel whose lanes differ only in offset and amplitudes: each `sin` is
/// computed once for all lanes. The sum is formed in [`Disturbance::value`]'s order, so each
/// lane is bit for bit its scalar value.
#[derive(Clone, Copy, Debug)]
struct SharedSines<T> {
    /// `None`: the lanes' sinusoids differ, or a lane has noise or slip bursts (evaluated lane
    /// by lane).
    lanes: Option<LaneSines<T>>,
}

/// `offset + sum_j amp_j sin(freq_j t + phase_j)`: offsets and amplitudes per lane, frequencies
/// and phases shared.
#[derive(Clone, Copy, Debug)]
struct LaneSines<T> {
    offset: T,
    /// `(amp_j, freq_j, phase_j)`; the first `n` are used.
    sines: [(T, f64, f64); MAX_SINES],
    n: usize,
}

impl<T: Real> SharedSines<T> {
    fn new(d: &[Disturbance]) -> Self {
        let d0 = &d[0];
        let shared = d.iter().all(|x| {
            x.noise.is_none()
                && x.bursts.is_none()
                && x.n_sines == d0.n_sines
                && (0..d0.n_sines).all(|j| {
                    x.sines[j].freq.to_bits() == d0.sines[j].freq.to_bits()
                        && x.sines[j].phase.to_bits() == d0.sines[j].phase.to_bits()
                })
        });
        let g = |f: &dyn Fn(&Disturbance) -> f64| T::from_fn(|i| f(&d[i]));
        Self {
            lanes: shared.then(|| {
                let sines = core::array::from_fn(|j| {
                    let s0 = d0.sines[j];
                    (g(&|x| x.sines[j].amp), s0.freq, s0.phase)
                });
                LaneSines {
                    offset: g(&|x| x.offset),
                    sines,
                    n: d0.n_sines,
                }
            }),
        }
    }

    #[inline(always)]
    fn value(&self, d: &[Disturbance; MAX_LANES], t: f64) -> T {
        match &self.lanes {
            Some(LaneSines { offset, sines, n }) => {
                crate::disturbance::sine_sum(*offset, sines[..*n].iter().copied(), t)
            }
            None => T::from_fn(|i| d[i].value(t)),
        }
    }
}

impl<T: Real> LaneConfig<T> {
    /// Pack `cfgs` (exactly `T::LANES`), or `None` when their `dt` or robot differs, or some
    /// have a saturation or measurement noise and others not.
    pub fn gather(cfgs: &[SimConfig]) -> Option<Self> {
        if cfgs.len() != T::LANES {
            return None;
        }
        let c0 = &cfgs[0];
        let same = cfgs.iter().all(|c| {
            c.dt == c0.dt
                && c.saturation.is_some() == c0.saturation.is_some()
                && c.noise.is_some() == c0.noise.is_some()
                && c.robot == c0.robot
        });
        if !same {
            return None;
        }
        Some(Self::pack(cfgs))
    }

    /// Pack `cfgs` (`T::LANES` of them, of the same structure: see [`Self::gather`]).
    fn pack(cfgs: &[SimConfig]) -> Self {
        let c0 = &cfgs[0];
        let g = |f: &dyn Fn(&SimConfig) -> f64| T::from_fn(|i| f(&cfgs[i]));
        let per_lane = |f: &dyn Fn(&SimConfig) -> Disturbance| {
            core::array::from_fn(|i| f(&cfgs[i.min(cfgs.len() - 1)]))
        };
        let (d1, d2) = (per_lane(&|c| c.d1), per_lane(&|c| c.d2));
        Self {
            dt: c0.dt,
            pose0: LanePose {
                x: g(&|c| c.pose0.x),
                y: g(&|c| c.pose0.y),
                theta: g(&|c| c.pose0.theta),
            },
            d1,
            d2,
            saturation: c0.saturation.map(|_| {
                (
                    g(&|c| c.saturation.map_or(f64::NAN, |s| s.0)),
                    g(&|c| c.saturation.map_or(f64::NAN, |s| s.1)),
                )
            }),
            noise: c0.noise.map(|n0| {
                core::array::from_fn(|i| cfgs.get(i).and_then(|c| c.noise).unwrap_or(n0))
            }),
            shared: [
                SharedSines::new(&d1[..T::LANES]),
                SharedSines::new(&d2[..T::LANES]),
            ],
            robot: c0.robot,
        }
    }
}

impl LaneConfig<f64> {
    /// `cfg` as one lane.
    pub fn one(cfg: &SimConfig) -> Self {
        Self::pack(core::slice::from_ref(cfg))
    }
}

/// What a sample reports, per lane.
#[derive(Clone, Copy, Debug)]
pub struct LaneRecord<T> {
    /// `t_k`.
    pub t: f64,
    /// The true pose.
    pub pose: LanePose<T>,
    /// The reference's time-only part at `t_k` (its `theta_d` field is not used: see
    /// `theta_d`).
    pub r: RefSample,
    /// `theta_d` per lane.
    pub theta_d: T,
    /// The true tracking error (4).
    pub e: Vector3<T>,
    /// The input held over `[t_k, t_k + dt)` (on the wheels, with a robot).
    pub input: LaneInput<T>,
    /// The controller's last command (`input` without a robot; with one, before the delay and
    /// the limits).
    pub commanded: LaneInput<T>,
    /// The lanes whose `input` a limit changed (the scenario's saturation or the robot's
    /// limits), as a bit mask.
    pub saturated: u64,
    /// `(d1(t_k), d2(t_k))`.
    pub d: Vector2<T>,
}

#[derive(Clone, Copy)]
struct Held<T, H> {
    /// The input on the plant.
    input: LaneInput<T>,
    /// The input that drives the controller's states.
    ctrl_input: LaneInput<T>,
    /// The controller's context is held over the step (a robot's controller whose states run on
    /// the measurement of its last sample).
    ctrl_held: bool,
    /// The controller sampled at this step (what it computed from `ctx.e` may be reused).
    sampled_now: bool,
    /// The reference at `t_k`.
    r: RefSample,
    /// `(sin, cos)` of the true heading at `t_k`.
    sc: (T, T),
    hold: H,
    noise: Option<Vector3<T>>,
    ctx: LaneContext<T>,
    d: Vector2<T>,
}

/// What a step's sample holds for the plant and the controller's states.
#[derive(Clone, Copy)]
struct Commanded<T, H> {
    /// The input on the plant.
    input: LaneInput<T>,
    /// The input that drives the controller's states.
    ctrl_input: LaneInput<T>,
    /// The controller's last command.
    commanded: LaneInput<T>,
    /// The lanes whose `input` a limit changed.
    saturated: u64,
    hold: H,
    /// The context of the states' first RK4 stage.
    ctx: LaneContext<T>,
    ctrl_held: bool,
    sampled_now: bool,
}

/// The closed loop of `T::LANES` scenarios that share the reference `P` and the structure of
/// the controller `C`.
pub struct LaneSimulator<T: Real, P: Path, C: LaneController<T>> {
    path: P,
    controller: C,
    cfg: LaneConfig<T>,
    k: u64,
    /// `(x, y, theta, theta_d)` per lane.
    plant: Vector4<T>,
    ctrl: C::State,
    held: Option<Held<T, C::Hold>>,
    e_bound: [f64; MAX_LANES],
    e_bound_sq: T,
    stops: Stops,
    /// The robot layer's state (untouched without a robot, `cfg.robot`).
    robot: RobotState<T, C::Hold>,
}

/// The robot layer's state: the commands in flight, the one on the wheels, and what the
/// controller's last sample left.
#[derive(Clone, Copy)]
struct RobotState<T, H> {
    in_flight: InFlight<T>,
    /// The command on the wheels, the step at which it was applied, and the lanes in which a
    /// limit changed it.
    applied: LaneInput<T>,
    applied_at: u64,
    saturated: u64,
    /// The last sample's context, hold data and command.
    last: Option<(LaneContext<T>, H, LaneInput<T>)>,
}

/// Which lanes still run, and how each of the others stopped.
#[derive(Clone, Copy, Debug)]
struct Stops {
    live: u64,
    stops: [Option<(u64, SimFault)>; MAX_LANES],
}

impl Stops {
    /// Every one of `lanes` lanes running.
    fn new(lanes: usize) -> Self {
        Self {
            live: (1u64 << lanes) - 1,
            stops: [None; MAX_LANES],
        }
    }

    /// Retire the live lanes of `bits` at step `k`, time `t`, with `reason(lane)`.
    fn retire(&mut self, bits: u64, k: u64, t: f64, reason: impl Fn(usize) -> StopReason) {
        let new = bits & self.live;
        if new == 0 {
            return;
        }
        for i in 0..MAX_LANES {
            if new & (1 << i) != 0 {
                self.stops[i] = Some((
                    k,
                    SimFault {
                        t,
                        reason: reason(i),
                    },
                ));
            }
        }
        self.live &= !new;
    }

    /// Retire the lanes with a controller fault, classified as the scalar simulator does.
    fn retire_faults(&mut self, faults: &LaneFaults, k: u64, t: f64, during: Quantity) {
        let f = *faults;
        self.retire(f.any(), k, t, |i| {
            let fault = if f.barrier & (1 << i) != 0 {
                let (value, bound) = f.barrier_value[i];
                Fault::BarrierViolated(BarrierCrossed { value, bound })
            } else {
                Fault::NonFinite
            };
            SimFault::from_controller(t, fault, during).reason
        });
    }

    /// The faults of an evaluation that is about to start: the stopped lanes count as faulted,
    /// so that a controller may skip them (a scalar controller is not called after its stop).
    fn faults(&self, lanes: usize) -> LaneFaults {
        LaneFaults {
            non_finite: !self.live & ((1u64 << lanes) - 1),
            ..LaneFaults::default()
        }
    }

    /// The checks of the scalar simulator's inputs (reference, disturbance, measurement,
    /// tracking error), in its order.
    #[inline(always)]
    fn check_inputs<T: Real>(
        &mut self,
        k: u64,
        t: f64,
        ctx: &LaneContext<T>,
        noise: &Option<Vector3<T>>,
        d: &Vector2<T>,
    ) {
        if !reference_finite(&ctx.r) {
            self.retire(u64::MAX, k, t, non_finite(Quantity::Reference));
        }
        self.retire(!d.finite_bits(), k, t, non_finite(Quantity::Disturbance));
        if let Some(n) = noise {
            self.retire(!n.finite_bits(), k, t, non_finite(Quantity::Measurement));
        }
        self.retire(
            !ctx.e.finite_bits(),
            k,
            t,
            non_finite(Quantity::TrackingError),
        );
    }
}

/// The stop reason "`q` became non-finite", for every lane.
fn non_finite(q: Quantity) -> impl Fn(usize) -> StopReason {
    move |_| StopReason::NonFinite(q)
}

impl<T: Real, P: Path, C: LaneController<T>> LaneSimulator<T, P, C> {
    /// Set up every lane at `t = 0`, as [`Simulator::new`](crate::Simulator::new); a lane that
    /// the scalar simulator would refuse is retired at once with the same fault.
    pub fn new(path: P, mut controller: C, cfg: LaneConfig<T>) -> Self {
        let p = cfg.pose0;
        let plant = Vector4::new(p.x, p.y, p.theta, T::splat(path.theta_d0()));
        let noise = Self::noise_at(&cfg, 0);
        let (ctx, _) = Self::context(&path, 0.0, &plant, &noise);
        let d = Self::disturbance_at(&cfg, 0.0);
        let mut stops = Stops::new(T::LANES);
        stops.retire(!plant.finite_bits(), 0, 0.0, non_finite(Quantity::State));
        stops.check_inputs(0, 0.0, &ctx, &noise, &d);
        let mut faults = stops.faults(T::LANES);
        let ctrl = controller.init(&ctx, &mut faults);
        stops.retire_faults(&faults, 0, 0.0, Quantity::ControllerState);
        Self {
            path,
            controller,
            cfg,
            k: 0,
            plant,
            ctrl,
            held: None,
            e_bound: [f64::INFINITY; MAX_LANES],
            e_bound_sq: T::splat(f64::INFINITY),
            stops,
            robot: RobotState {
                in_flight: InFlight::new(),
                applied: LaneInput {
                    v: T::zero(),
                    omega: T::zero(),
                },
                applied_at: 0,
                saturated: 0,
                last: None,
            },
        }
    }

    /// The lanes still running, as a bit mask.
    pub fn live(&self) -> u64 {
        self.stops.live
    }

    /// How lane `i` stopped: the step index and the fault, or `None` while it runs.
    pub fn stop(&self, i: usize) -> Option<(u64, SimFault)> {
        self.stops.stops[i]
    }

    /// Current time `t_k = k dt`.
    pub fn time(&self) -> f64 {
        self.k as f64 * self.cfg.dt
    }

    /// Step index `k`.
    pub fn step_index(&self) -> u64 {
        self.k
    }

    /// The reference.
    pub fn path(&self) -> &P {
        &self.path
    }

    /// The controller.
    pub fn controller(&self) -> &C {
        &self.controller
    }

    /// The controller, to change.
    pub fn controller_mut(&mut self) -> &mut C {
        &mut self.controller
    }

    /// The controller's internal state.
    pub fn controller_state(&self) -> &C::State {
        &self.ctrl
    }

    /// `(x, y, theta, theta_d)` per lane.
    pub fn plant(&self) -> &Vector4<T> {
        &self.plant
    }

    /// Set the divergence bound of each lane (see
    /// [`Simulator::set_divergence_bound`](crate::Simulator::set_divergence_bound)).
    pub fn set_divergence_bounds(&mut self, bound: [f64; MAX_LANES]) {
        self.e_bound = bound;
        self.e_bound_sq = T::from_fn(|i| bound[i] * bound[i]);
    }

    /// The divergence bound of each lane (infinite: none).
    pub fn divergence_bounds(&self) -> &[f64; MAX_LANES] {
        &self.e_bound
    }

    /// Retire the live lanes of `bits` at `t` with `reason(lane)`.
    fn retire(&mut self, bits: u64, t: f64, reason: impl Fn(usize) -> StopReason) {
        self.stops.retire(bits, self.k, t, reason);
    }

    #[inline(always)]
    fn noise_at(cfg: &LaneConfig<T>, k: u64) -> Option<Vector3<T>> {
        cfg.noise.as_ref().map(|n| {
            let mut v = [Vector3::zeros(); MAX_LANES];
            for (v, n) in v.iter_mut().zip(n).take(T::LANES) {
                *v = n.at(k);
            }
            Vector3::from_fn(|c, _| T::from_fn(|i| v[i][c]))
        })
    }

    #[inline(always)]
    fn disturbance_at(cfg: &LaneConfig<T>, t: f64) -> Vector2<T> {
        Vector2::new(
            cfg.shared[0].value(&cfg.d1, t),
            cfg.shared[1].value(&cfg.d2, t),
        )
    }

    /// The context at `t` from the plant state and `(sin, cos)` of the true heading.
    #[inline(always)]
    fn context(
        path: &P,
        t: f64,
        plant: &Vector4<T>,
        noise: &Option<Vector3<T>>,
    ) -> (LaneContext<T>, (T, T)) {
        Self::context_at(sample(path, t, 0.0), t, plant, noise)
    }

    #[inline(always)]
    fn context_at(
        r: RefSample,
        t: f64,
        pl: &Vector4<T>,
        noise: &Option<Vector3<T>>,
    ) -> (LaneContext<T>, (T, T)) {
        let sc = sin_cos(pl[2]);
        let pose = LanePose {
            x: pl[0],
            y: pl[1],
            theta: pl[2],
        };
        let ctx = match noise {
            None => LaneContext::new(t, pose, sc, r, pl[3]),
            Some(n) => {
                let m = LanePose {
                    x: pose.x + n[0],
                    y: pose.y + n[1],
                    theta: pose.theta + n[2],
                };
                LaneContext::new(t, m, sin_cos(m.theta), r, pl[3])
            }
        };
        (ctx, sc)
    }

    /// Sample every live lane at `t_k` and hold its input, as
    /// [`Simulator::sample`](crate::Simulator::sample); the lanes that fail are retired.
    #[inline(always)]
    pub fn sample(&mut self) -> LaneRecord<T> {
        let t = self.time();
        let noise = Self::noise_at(&self.cfg, self.k);
        let (ctx, sc) = Self::context(&self.path, t, &self.plant, &noise);
        let d = Self::disturbance_at(&self.cfg, t);
        self.stops.check_inputs(self.k, t, &ctx, &noise, &d);
        let e = match noise {
            Some(_) => {
                let pose = LanePose {
                    x: self.plant[0],
                    y: self.plant[1],
                    theta: self.plant[2],
                };
                tracking_error(&pose, sc, &ctx.r, self.plant[3])
            }
            None => ctx.e,
        };
        self.retire(!e.finite_bits(), t, non_finite(Quantity::TrackingError));
        let over = e.dot(&e).gt(self.e_bound_sq).bits();
        if over & self.stops.live != 0 {
            let (norm, bound) = (e.dot(&e).sqrt(), self.e_bound);
            self.retire(over, t, |i| StopReason::ErrorBound {
                e_norm: norm.lane(i),
                bound: bound[i],
            });
        }
        let cmd = match self.cfg.robot {
            None => {
                let (input, hold, saturated) = self.command(t, &ctx);
                Commanded {
                    input,
                    ctrl_input: input,
                    commanded: input,
                    saturated,
                    hold,
                    ctx,
                    ctrl_held: false,
                    sampled_now: true,
                }
            }
            Some(robot) => self.robot_command(&robot, t, &ctx),
        };
        self.held = Some(Held {
            input: cmd.input,
            ctrl_input: cmd.ctrl_input,
            ctrl_held: cmd.ctrl_held,
            sampled_now: cmd.sampled_now,
            r: ctx.r,
            sc,
            hold: cmd.hold,
            noise,
            ctx: cmd.ctx,
            d,
        });
        LaneRecord {
            t,
            pose: LanePose {
                x: self.plant[0],
                y: self.plant[1],
                theta: self.plant[2],
            },
            r: ctx.r,
            theta_d: self.plant[3],
            e,
            input: cmd.input,
            commanded: cmd.commanded,
            saturated: cmd.saturated,
            d,
        }
    }

    /// The controller sampled at `c`: its command (saturated as `cfg.saturation` says), hold
    /// data and the lanes that the saturation changed; the lanes whose sample fails are retired.
    #[inline(always)]
    fn command(&mut self, t: f64, c: &LaneContext<T>) -> (LaneInput<T>, C::Hold, u64) {
        let mut faults = self.stops.faults(T::LANES);
        let (mut u, hold) = self.controller.sample(c, &self.ctrl, &mut faults);
        self.stops
            .retire_faults(&faults, self.k, t, Quantity::Input);
        let mut saturated = 0;
        if let Some((vm, wm)) = self.cfg.saturation {
            let raw = u;
            u = u.saturate(vm, wm);
            saturated = u.changed_bits(&raw);
        }
        self.retire(!u.finite_bits(), t, non_finite(Quantity::Input));
        (u, hold, saturated)
    }

    /// The step's command with a robot layer: the controller samples the quantised measurement
    /// every period, its command travels for the delay and is limited on the wheels.
    #[inline(always)]
    fn robot_command(
        &mut self,
        robot: &Robot,
        t: f64,
        ctx: &LaneContext<T>,
    ) -> Commanded<T, C::Hold> {
        let k = self.k;
        let last = self.robot.last;
        let sampled_now = last.is_none() || k.is_multiple_of(u64::from(robot.period));
        let (c, hold, commanded) = match last {
            Some(last) if !sampled_now => last,
            _ => {
                let c = if robot.pose_quantum == [0.0; 3] {
                    *ctx
                } else {
                    let m = quantise_pose(&ctx.pose, &robot.pose_quantum);
                    LaneContext::new(t, m, sin_cos(m.theta), ctx.r, ctx.theta_d)
                };
                let (u, hold, saturated) = self.command(t, &c);
                self.robot
                    .in_flight
                    .send(k + u64::from(robot.delay), u, saturated);
                self.robot.last = Some((c, hold, u));
                (c, hold, u)
            }
        };
        let rs = &mut self.robot;
        if let Some((u, saturated)) = rs.in_flight.arrived(k) {
            let since = (k - rs.applied_at) as f64 * self.cfg.dt;
            rs.applied = limit_command(robot, u, rs.applied, since);
            rs.applied_at = k;
            rs.saturated = saturated | rs.applied.changed_bits(&u);
        }
        let input = rs.applied;
        let saturated = rs.saturated;
        self.retire(!input.finite_bits(), t, non_finite(Quantity::Input));
        Commanded {
            input,
            ctrl_input: match robot.states {
                StatesInput::Applied => input,
                StatesInput::Computed => commanded,
            },
            commanded,
            saturated,
            hold,
            // The states' first stage: the sample's context, or the measurement of this step.
            ctx: if robot.held_measurement || sampled_now {
                c
            } else {
                *ctx
            },
            ctrl_held: robot.held_measurement,
            sampled_now,
        }
    }

    /// Advance every lane over `[t_k, t_k + dt]` with its held input (one RK4 step), as
    /// [`Simulator::advance`](crate::Simulator::advance); the lanes that fail are retired.
    ///
    /// # Panics
    /// If called before [`Self::sample`].
    #[inline(always)]
    pub fn advance(&mut self) {
        let held = self.held.expect("sample() must precede advance()");
        let t0 = self.time();
        let dt = self.cfg.dt;
        let (t_mid, t_end) = (t0 + 0.5 * dt, t0 + dt);
        let r_mid = sample(&self.path, t_mid, 0.0);
        let r_end = sample(&self.path, t_end, 0.0);
        let d_mid = Self::disturbance_at(&self.cfg, t_mid);
        let d_end = Self::disturbance_at(&self.cfg, t_end);
        let mut faults = self.stops.faults(T::LANES);
        let ctrl = &self.controller;
        let f = |stage: Stage, t: f64, y: &(Vector4<T>, C::State)| {
            let pl = &y.0;
            let (ctx, d, sc, omega_d) = match stage {
                // k1 evaluates at (t_k, state_k): the sample's context, bit for bit.
                Stage::Start => (held.ctx, held.d, held.sc, held.r.omega_d),
                Stage::Mid1 | Stage::Mid2 | Stage::End => {
                    let (r, d) = if stage == Stage::End {
                        (r_end, d_end)
                    } else {
                        (r_mid, d_mid)
                    };
                    if held.ctrl_held {
                        // A sampled controller sees the measurement of its last sample.
                        (held.ctx, d, sin_cos(pl[2]), r.omega_d)
                    } else {
                        let (ctx, sc) = Self::context_at(r, t, pl, &held.noise);
                        (ctx, d, sc, r.omega_d)
                    }
                }
            };
            let rate = unicycle_rate(sc, &held.input, &d);
            // What the sample computed from its `e` is reused where the stage sees that `e`: the
            // first stage of a step that sampled, or every stage with the context held.
            let first = (stage == Stage::Start && held.sampled_now) || held.ctrl_held;
            let (hold, u) = (&held.hold, &held.ctrl_input);
            let xc = ctrl.rate(&ctx, first, &y.1, hold, u, &mut faults);
            (
                Vector4::new(rate[0], rate[1], rate[2], T::splat(omega_d)),
                xc,
            )
        };
        let y1 = rk4_step_lanes(t0, dt, &(self.plant, self.ctrl), f);
        self.stops
            .retire_faults(&faults, self.k, t0, Quantity::ControllerState);
        let bad = !y1.finite_bits() | y1.blowup_bits();
        if bad & self.stops.live != 0 {
            let refs_ok = reference_finite(&r_mid) && reference_finite(&r_end);
            let d_ok = d_mid.finite_bits() & d_end.finite_bits();
            let (plant_ok, ctrl_ok) = (y1.0.finite_bits(), y1.1.finite_bits());
            let plant_big = y1.0.blowup_bits();
            self.retire(bad, t0, |i| {
                let lane = |bits: u64| bits & (1 << i) != 0;
                if !refs_ok {
                    StopReason::NonFinite(Quantity::Reference)
                } else if !lane(d_ok) {
                    StopReason::NonFinite(Quantity::Disturbance)
                } else if !lane(plant_ok) {
                    StopReason::NonFinite(Quantity::State)
                } else if !lane(ctrl_ok) {
                    StopReason::NonFinite(Quantity::ControllerState)
                } else if lane(plant_big) {
                    StopReason::BlowUp(Quantity::State)
                } else {
                    StopReason::BlowUp(Quantity::ControllerState)
                }
            });
        }
        // A step that stops every lane leaves the state at `t_k` (as the scalar loop does).
        if self.stops.live != 0 {
            self.plant = y1.0;
            self.ctrl = y1.1;
            self.k += 1;
        }
    }
}

/// How one lane's run ended: what a sweep keeps of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LaneOutcome {
    /// The metrics, as the scalar run's ([`Metrics::NONE`] if it stopped at `t = 0`).
    pub metrics: Metrics,
    /// Why it stopped early, or `None` if it reached the horizon.
    pub fault: Option<SimFault>,
    /// The time simulated, s.
    pub simulated_s: f64,
    /// The margins of [`LaneRunner::requirements`].
    pub requirements: RequirementsOutcome,
}

/// The run loop of the application's scalar runs (metrics online, the divergence rule set from
/// `|e(0)|`), over lanes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LaneRunner {
    /// Steps to the horizon.
    pub n_steps: u64,
    /// Start of the metrics window, s.
    pub window_start: f64,
    /// The diagonal of the reference's bounding box (see
    /// [`reference_bbox_diagonal`](crate::reference_bbox_diagonal)) for the divergence bound;
    /// `NaN` or infinite: no bound.
    pub bbox_diagonal: f64,
    /// The requirements whose margins each lane reports.
    pub requirements: Requirements,
}

impl LaneRunner {
    /// Run every lane of `sim` to the horizon or its stop. `poll(steps)` is called every 4096
    /// steps; returning `false` abandons the batch (`None`).
    #[inline(always)]
    pub fn run<T: Real, P: Path, C: LaneController<T>>(
        &self,
        sim: &mut LaneSimulator<T, P, C>,
        mut poll: impl FnMut(u64) -> bool,
    ) -> Option<[LaneOutcome; MAX_LANES]> {
        let n = self.n_steps;
        let dt = sim.cfg.dt;
        let period = sim.cfg.robot.map_or(1, |r| r.period);
        let mut acc =
            [MetricsAccumulator::new(self.window_start).with_control_period(period); MAX_LANES];
        let has_barrier = sim.controller().barrier().is_some();
        let mut req = [RequirementsAccumulator::new(self.requirements, has_barrier); MAX_LANES];
        let active = req[0].is_active();
        let mut bounds = [f64::INFINITY; MAX_LANES];
        let lanes = |bits: u64| (0..T::LANES).filter(move |i| bits & (1 << i) != 0);
        for k in 0..=n {
            if sim.live() == 0 {
                break;
            }
            let rec = sim.sample();
            let ok = sim.live();
            let e_norm = rec.e.dot(&rec.e).sqrt();
            if k == 0 {
                let mut bound = [f64::INFINITY; MAX_LANES];
                for i in lanes(ok) {
                    bound[i] = divergence_bound(self.bbox_diagonal, e_norm.lane(i));
                }
                sim.set_divergence_bounds(bound);
                bounds = bound;
            }
            let (lateral, heading) = path_errors_lanes(&rec.pose, &rec.r, rec.theta_d);
            for i in lanes(ok) {
                acc[i].push_errors(rec.t, e_norm.lane(i), lateral.lane(i), heading.lane(i));
            }
            if active {
                let barrier = sim.controller().barrier();
                for i in lanes(ok) {
                    let r = &mut req[i];
                    r.push_errors(rec.t, e_norm.lane(i), lateral.lane(i), bounds[i]);
                    if let Some((value, bound)) = barrier {
                        r.push_barrier(rec.t, value.lane(i), bound.lane(i));
                    }
                    if k < n {
                        let c = &rec.commanded;
                        r.push_command(rec.t, c.v.lane(i), c.omega.lane(i));
                    }
                }
            }
            if k == n {
                break;
            }
            for i in lanes(ok) {
                let (v, omega) = (rec.input.v.lane(i), rec.input.omega.lane(i));
                acc[i].push_applied(v, omega, dt, rec.saturated & (1 << i) != 0);
            }
            sim.advance();
            if k % 4096 == 4095 && !poll(4096) {
                return None;
            }
        }
        Some(core::array::from_fn(|i| {
            let (k, fault) = match sim.stop(i) {
                Some((k, f)) => (k, Some(f)),
                None => (sim.k, None),
            };
            LaneOutcome {
                metrics: acc[i].finish(),
                fault,
                simulated_s: k as f64 * dt,
                requirements: req[i].finish(fault.as_ref()),
            }
        }))
    }
}
