//! Construction of the core objects from a scenario: the reference, the disturbances, the
//! simulation configuration.

use crate::error::Result;
use crate::scenario::rules::err;
use crate::scenario::{ChannelCfg, ReferenceCfg, Scenario};
use crate::spline::{RefPath, WaypointSpline};
use nalgebra::{Vector2, Vector3};
use neurotrack_core::prelude::*;
use neurotrack_core::reference::Curve;
use neurotrack_core::MeasurementNoise;
use neurotrack_core::{Disturbance, PiecewiseNoise, Sine, SlipBursts, MAX_SINES};
use std::sync::Arc;

impl Scenario {
    /// The reference.
    pub fn path(&self) -> Result<RefPath> {
        let curve = match &self.reference {
            ReferenceCfg::Waypoints { points, speed, .. } => {
                let spline = RefPath::Spline(Arc::new(WaypointSpline::new(points, *speed)?));
                return Ok(RefPath::scaled(spline, self.reference.time_scale()));
            }
            ReferenceCfg::Lissajous {
                w0,
                a_x,
                a_y,
                center,
                ..
            } => Curve::Lissajous(Lissajous {
                w0: *w0,
                a_x: *a_x,
                a_y: *a_y,
                center: Vector2::from(*center),
            }),
            ReferenceCfg::Circle {
                radius,
                rate,
                phase,
                center,
                ..
            } => Curve::Circle(Circle {
                radius: *radius,
                rate: *rate,
                phase: *phase,
                center: Vector2::from(*center),
            }),
            ReferenceCfg::Line {
                start,
                speed,
                heading,
                ..
            } => Curve::Line(Line {
                start: Vector2::from(*start),
                speed: *speed,
                heading: *heading,
            }),
            ReferenceCfg::Sine {
                amplitude,
                wavenumber,
                speed_x,
                start,
                ..
            } => Curve::Sine(SinePath {
                amplitude: *amplitude,
                wavenumber: *wavenumber,
                speed_x: *speed_x,
                start: Vector2::from(*start),
            }),
        };
        Ok(RefPath::scaled(
            RefPath::Curve(curve),
            self.reference.time_scale(),
        ))
    }

    fn channel(cfg: &ChannelCfg, field: &str) -> Result<Disturbance> {
        let mut d = Disturbance::constant(cfg.offset);
        if cfg.sines.len() > MAX_SINES {
            return Err(err(
                &format!("{field}.sines"),
                format!("at most {MAX_SINES} sinusoids"),
            ));
        }
        check_sines(cfg, field)?;
        for s in &cfg.sines {
            d.push_sine(Sine {
                amp: s.amp,
                freq: s.freq,
                phase: s.phase,
            });
        }
        if let Some(bl) = cfg.band_limited {
            use rand::{Rng, SeedableRng};
            if bl.n == 0 || cfg.sines.len() + bl.n > MAX_SINES {
                return Err(err(
                    &format!("{field}.band_limited.n"),
                    format!("must be >= 1, and sines + n at most {MAX_SINES}"),
                ));
            }
            if !(bl.max_freq > 0.0) || !(bl.amplitude >= 0.0) {
                return Err(err(
                    &format!("{field}.band_limited"),
                    "needs max_freq > 0 and amplitude >= 0",
                ));
            }
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(bl.seed);
            for _ in 0..bl.n {
                let freq = bl.max_freq * (1.0 - rng.random::<f64>());
                let phase = 2.0 * std::f64::consts::PI * rng.random::<f64>();
                d.push_sine(Sine {
                    amp: bl.amplitude / bl.n as f64,
                    freq,
                    phase,
                });
            }
        }
        if let Some(n) = cfg.noise {
            if !(n.hold > 0.0) {
                return Err(err(&format!("{field}.noise.hold"), "must be > 0"));
            }
            if n.lo > n.hi {
                return Err(err(&format!("{field}.noise"), "lo must be <= hi"));
            }
            d.noise = Some(PiecewiseNoise {
                lo: n.lo,
                hi: n.hi,
                hold: n.hold,
                seed: n.seed,
            });
        }
        if let Some(b) = cfg.bursts {
            if !(b.period > 0.0) {
                return Err(err(&format!("{field}.bursts.period"), "must be > 0"));
            }
            if !(b.duration >= 0.0 && b.duration <= b.period) {
                return Err(err(
                    &format!("{field}.bursts.duration"),
                    "must be in [0, period]",
                ));
            }
            d.bursts = Some(SlipBursts {
                start: b.start,
                period: b.period,
                duration: b.duration,
                depth: b.depth,
            });
        }
        Ok(d)
    }

    /// The core simulation configuration (without validation of the paper's assumptions).
    pub fn sim_config(&self) -> Result<SimConfig> {
        Ok(SimConfig {
            dt: self.dt,
            pose0: Pose::new(
                self.initial_pose.x,
                self.initial_pose.y,
                self.initial_pose.theta,
            ),
            d1: Self::channel(&self.disturbance.d1, "disturbance.d1")?,
            d2: Self::channel(&self.disturbance.d2, "disturbance.d2")?,
            saturation: self.saturation.map(|s| (s.v_max, s.omega_max)),
            noise: self.noise.map(|n| MeasurementNoise {
                std: Vector3::from(n.std),
                seed: n.seed,
            }),
            robot: self.robot_cfg()?.map(|r| self.robot_layer(&r)),
        })
    }

    /// `robot` resolved: a preset's table, or the table over its `preset`; `None` without one.
    /// An unknown preset is refused, naming the known ones.
    pub fn robot_cfg(&self) -> Result<Option<crate::scenario::RobotCfg>> {
        let preset = |name: &str, field: &str| {
            crate::scenario::robot_preset(name)
                .map(|p| p.cfg.clone())
                .ok_or_else(|| {
                    let known: Vec<&str> = crate::scenario::ROBOTS.iter().map(|r| r.name).collect();
                    err(
                        field,
                        format!(
                            "unknown robot `{}`; known: {}",
                            crate::output::printable(name),
                            known.join(", ")
                        ),
                    )
                })
        };
        Ok(match &self.robot {
            None => None,
            Some(crate::scenario::RobotSpec::Preset(name)) => Some(preset(name, "robot")?),
            Some(crate::scenario::RobotSpec::Table(t)) => Some(match &t.preset {
                Some(name) => t.over(&preset(name, "robot.preset")?),
                None => t.clone(),
            }),
        })
    }

    /// Put the robot preset `name` under this scenario's robot: `robot = "NAME"`, or the
    /// `preset` of its `[robot]` table (whose own fields still win). Refused if unknown.
    pub fn set_robot(&mut self, name: &str) -> Result<()> {
        self.robot = Some(match self.robot.take() {
            Some(crate::scenario::RobotSpec::Table(mut t)) => {
                t.preset = Some(name.to_string());
                crate::scenario::RobotSpec::Table(t)
            }
            _ => crate::scenario::RobotSpec::Preset(name.to_string()),
        });
        self.robot_cfg().map(|_| ())
    }

    /// The core's robot layer of `[robot]` (validated by `check`: the period and the delay are
    /// whole multiples of `dt`).
    pub(crate) fn robot_layer(&self, r: &crate::scenario::RobotCfg) -> neurotrack_core::Robot {
        let steps = |s: f64| (s / self.dt).round() as u32;
        let inf = |x: Option<f64>| x.unwrap_or(f64::INFINITY);
        let wheels = match (r.wheel_radius, r.track_width) {
            (Some(radius), Some(track)) => Some(neurotrack_core::Wheels {
                radius,
                track,
                speed_max: inf(r.wheel_speed_max),
                accel_max: inf(r.wheel_accel_max),
            }),
            _ => None,
        };
        neurotrack_core::Robot {
            period: steps(r.control_period.unwrap_or(self.dt)).max(1),
            delay: steps(r.delay.unwrap_or(0.0)),
            v_max: inf(r.v_max),
            omega_max: inf(r.omega_max),
            a_max: inf(r.a_max),
            alpha_max: inf(r.alpha_max),
            wheels,
            pose_quantum: r.pose_quantum.unwrap_or([0.0; 3]),
            held_measurement: r.held_measurement.unwrap_or(false),
            states: match r.states {
                crate::scenario::StatesCfg::Applied => neurotrack_core::StatesInput::Applied,
                crate::scenario::StatesCfg::Computed => neurotrack_core::StatesInput::Computed,
            },
        }
    }

    /// The tracking error (4) at `t = 0`.
    pub fn initial_error(&self) -> Vector3<f64> {
        let Ok(path) = self.path() else {
            return Vector3::repeat(f64::NAN);
        };
        let r = neurotrack_core::reference::sample(&path, 0.0, path.theta_d0());
        let p = &self.initial_pose;
        neurotrack_core::error::tracking_error(&Pose::new(p.x, p.y, p.theta), &r)
    }
}

/// The overflow bounds of a channel's sinusoids: `freq`, `phase` and `band_limited.max_freq` at
/// most [`crate::limits::MAX_PARAMETER_MAGNITUDE`] (a larger `freq * t` overflows to NaN).
fn check_sines(cfg: &ChannelCfg, field: &str) -> Result<()> {
    use crate::limits::MAX_PARAMETER_MAGNITUDE as MAX;
    use crate::scenario::rules::check_magnitude;
    check_magnitude(
        &format!("{field}.sines.freq"),
        cfg.sines.iter().map(|s| s.freq),
        MAX,
    )?;
    check_magnitude(
        &format!("{field}.sines.phase"),
        cfg.sines.iter().map(|s| s.phase),
        MAX,
    )?;
    if let Some(bl) = cfg.band_limited {
        check_magnitude(
            &format!("{field}.band_limited.max_freq"),
            [bl.max_freq],
            MAX,
        )?;
    }
    Ok(())
}
