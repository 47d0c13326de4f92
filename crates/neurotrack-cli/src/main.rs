//! `neurotrack`: robust trajectory tracking of unicycle robots, from the command line.
//!
//! A thin layer over the `neurotrack` library: it parses arguments, calls the library, draws
//! progress bars and maps errors to exit codes (2: bad configuration, 3: infeasible or failed
//! design, 4: a run that did not finish ok, 5: `falsify` found a run that breaks a requirement,
//! 130: cancelled, 1: anything else).

mod progress;

use clap::{Parser, Subcommand};
use neurotrack::scenario::{Scenario, PRESETS};
use neurotrack::{ControllerKind, Error, RunOptions};
use std::path::PathBuf;
use std::process::ExitCode;

/// The process exit code for an error of the library.
fn exit_code(e: &Error) -> u8 {
    match e {
        Error::Config { .. } | Error::Parse { .. } | Error::Json { .. } => 2,
        Error::DesignInfeasible { .. } | Error::Design { .. } => 3,
        Error::Cancelled => 130,
        _ => 1,
    }
}

fn parse_controller(name: &str) -> neurotrack::Result<ControllerKind> {
    name.parse()
}

fn parse_controllers(names: &[String]) -> neurotrack::Result<Vec<ControllerKind>> {
    names.iter().map(|n| parse_controller(n)).collect()
}

#[derive(Parser)]
#[command(
    name = "neurotrack",
    version,
    about = "Robust trajectory tracking of unicycle robots: the DNN + ISM controller of the paper, comparisons and robustness studies"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// Where a scenario comes from.
#[derive(clap::Args, Clone)]
struct Source {
    /// An embedded preset (see `neurotrack presets`).
    #[arg(long, conflicts_with = "config")]
    preset: Option<String>,
    /// A scenario TOML file.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Put a robot preset between the controller and the plant (turtlebot3-burger,
    /// turtlebot3-waffle-pi, clearpath-jackal): its limits, under the scenario's own `[robot]`
    /// fields.
    #[arg(long)]
    robot: Option<String>,
}

impl Source {
    fn load(&self) -> neurotrack::Result<Scenario> {
        let mut scn = match (&self.preset, &self.config) {
            (_, Some(path)) => Scenario::from_file(path)?,
            (Some(name), None) => Scenario::preset(name)?,
            (None, None) => Scenario::preset("paper")?,
        };
        if let Some(name) = &self.robot {
            scn.set_robot(name)?;
        }
        Ok(scn)
    }

    /// [`Self::load`] with the horizon overridden when given.
    fn load_for(&self, duration: Option<f64>) -> neurotrack::Result<Scenario> {
        let mut scn = self.load()?;
        if let Some(d) = duration {
            scn.duration = d;
        }
        Ok(scn)
    }
}

#[derive(Subcommand)]
enum Command {
    /// Simulate one scenario with one controller; writes timeseries.csv and metrics.json.
    Run {
        #[command(flatten)]
        source: Source,
        /// Controller name (default: the scenario's).
        #[arg(long)]
        controller: Option<String>,
        /// Override the horizon, s.
        #[arg(long, allow_negative_numbers = true)]
        duration: Option<f64>,
        /// Override the step, s.
        #[arg(long, allow_negative_numbers = true)]
        dt: Option<f64>,
        /// Output folder (default: out/run-NAME-CONTROLLER, with -design-auto or -design after
        /// it when --design is given; NAME is the scenario's name).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Write into a folder that holds files not written by neurotrack (they are kept).
        #[arg(long)]
        force: bool,
        /// Take the nominal gain K from an LMI design: `auto` (design now) or a design JSON file
        /// written by `neurotrack design --json`.
        #[arg(long)]
        design: Option<String>,
        /// Run the controller of a plugin (a shared library with the interface of
        /// crates/neurotrack-capi/include/neurotrack_plugin.h) instead of a built-in one.
        #[arg(long, conflicts_with_all = ["controller", "design"])]
        plugin: Option<PathBuf>,
    },
    /// Solve the LMIs of a scenario: P from inequality (15) and K from Theorem 2, certified.
    Design {
        #[command(flatten)]
        source: Source,
        /// Print one JSON object instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Reproduce the paper: runs, Figures 2-7, metrics.json, metrics.md and report.html.
    Paper {
        /// Output folder.
        #[arg(long, default_value = "paper-out")]
        out: PathBuf,
        /// Override the horizon, s (the paper: 60).
        #[arg(long, allow_negative_numbers = true)]
        duration: Option<f64>,
        /// Overwrite a folder that holds files not written by neurotrack.
        #[arg(long)]
        force: bool,
        /// Put a robot preset between every run's controller and plant (turtlebot3-burger,
        /// turtlebot3-waffle-pi, clearpath-jackal): the paper's controllers on that robot.
        #[arg(long)]
        robot: Option<String>,
    },
    /// Run one scenario with several controllers: metrics.json, metrics.md and overlay figures.
    Compare {
        #[command(flatten)]
        source: Source,
        /// Comma-separated controller names (default: all).
        #[arg(long, value_delimiter = ',')]
        controllers: Option<Vec<String>>,
        /// Override the horizon, s.
        #[arg(long, allow_negative_numbers = true)]
        duration: Option<f64>,
        /// Output folder.
        #[arg(long, default_value = "compare-out")]
        out: PathBuf,
        /// Overwrite a folder that holds files not written by neurotrack.
        #[arg(long)]
        force: bool,
        /// Add the controller of a plugin (repeatable; see `run --plugin`).
        #[arg(long)]
        plugin: Vec<PathBuf>,
    },
    /// Will it run on my robot? Every controller with the robot's limits at control periods
    /// of dt, 10, 20 and 50 ms, with no delay and one period of delay, on the reference as it is
    /// and slowed down to fit: verdicts.json, verdicts.md, robot_check_rms_e.svg/png,
    /// report.html.
    RobotCheck {
        #[command(flatten)]
        source: Source,
        /// Comma-separated controller names (default: all).
        #[arg(long, value_delimiter = ',')]
        controllers: Option<Vec<String>>,
        /// Override the horizon, s.
        #[arg(long, allow_negative_numbers = true)]
        duration: Option<f64>,
        /// Output folder.
        #[arg(long, default_value = "robot-check-out")]
        out: PathBuf,
        /// Overwrite a folder that holds files not written by neurotrack.
        #[arg(long)]
        force: bool,
    },
    /// What breaks my controller? Search a box of scenario parameters (disturbances, initial
    /// pose, any scalar path) for the run with the smallest requirement margin: search.csv,
    /// falsify.json, worst.toml, worst_CONTROLLER.toml, report.html, falsify_*.svg/png. Exit
    /// code 5 when a run broke a requirement, 0 when none did within the budget.
    Falsify {
        /// The falsify TOML file (a sweep file's keys with a [falsify] table).
        #[arg(long)]
        config: PathBuf,
        /// Output folder.
        #[arg(long, default_value = "falsify-out")]
        out: PathBuf,
        /// Overwrite a folder that holds files not written by neurotrack.
        #[arg(long)]
        force: bool,
    },
    /// Run a grid or Monte-Carlo sweep (in parallel): runs.csv, summary.json, summary.md.
    Sweep {
        /// The sweep TOML file.
        #[arg(long)]
        config: PathBuf,
        /// Output folder (default: out/NAME, or out/NAME/shard-I-of-N when sharded).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Run only shard I of N (0-based), e.g. `--shard 2/8`.
        #[arg(long, conflicts_with = "shards")]
        shard: Option<String>,
        /// Split into N shards and run the one named by SLURM_ARRAY_TASK_ID.
        #[arg(long)]
        shards: Option<usize>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        jobs: Option<usize>,
        /// Runs stepped at once per thread: 4 (the default) runs every controller in SIMD lanes
        /// (four at a time, eight on AVX-512), 1 one at a time; the results are the same bit
        /// for bit.
        #[arg(long, default_value_t = 4)]
        lanes: u64,
        /// Accepted for compatibility and without effect: `exact` and `vector` give the same
        /// bits (the lanes and the scalar runs share the project's own vectorised math).
        #[arg(long, default_value = "exact")]
        lane_math: String,
        /// Write into a folder that holds files not written by neurotrack (they are kept).
        #[arg(long)]
        force: bool,
        /// Put a robot preset under the base scenario's robot (as the sweep file's `robot`):
        /// recorded in sweep.json, so shards with different robots do not merge.
        #[arg(long)]
        robot: Option<String>,
        /// Add the controller of a plugin to every sample (repeatable; see `run --plugin`; one
        /// run at a time, recorded in sweep.json by its name).
        #[arg(long)]
        plugin: Vec<PathBuf>,
    },
    /// Merge the outputs of sweep shards into the summary a single run would give.
    Merge {
        /// The shard folders.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
        /// Write into a folder that holds files not written by neurotrack (they are kept).
        #[arg(long)]
        force: bool,
    },
    /// List the embedded presets and controllers, or print one preset as TOML.
    Presets {
        /// Print this preset as a complete TOML scenario, with each field's unit and rule as a
        /// comment.
        #[arg(long)]
        show: Option<String>,
    },
}

/// The default folder of `neurotrack run`: `out/run-NAME-CONTROLLER[-design[-auto]]`, so that
/// runs of different scenarios, controllers or gains do not overwrite each other. Characters of
/// the scenario's name other than ASCII letters, digits, `-`, `_` and `.` become `_`.
fn default_run_out(name: &str, controller: &str, design: Option<&str>) -> PathBuf {
    let safe: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "-_.".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect();
    let suffix = match design {
        None => "",
        Some("auto") => "-design-auto",
        Some(_) => "-design",
    };
    PathBuf::from("out").join(format!("run-{safe}-{controller}{suffix}"))
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    progress::install_signal_handler();
    match execute(cli.command) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(exit_code(&e))
        }
    }
}

fn execute(cmd: Command) -> neurotrack::Result<ExitCode> {
    match cmd {
        Command::Run {
            source,
            controller,
            duration,
            dt,
            out,
            force,
            design,
            plugin,
        } => {
            let mut scn = source.load()?;
            if let Some(d) = design.as_deref() {
                let gain = neurotrack::design::GainSource::parse(d);
                let k = neurotrack::design::apply_gain_source(&mut scn, &gain)?;
                if gain == neurotrack::design::GainSource::Auto {
                    eprintln!(
                        "using the designed K = [[{:.4}, {:.4}, {:.4}], [{:.4}, {:.4}, {:.4}]] (u0 = K e)",
                        k[(0, 0)], k[(0, 1)], k[(0, 2)], k[(1, 0)], k[(1, 1)], k[(1, 2)]
                    );
                }
            }
            if let Some(d) = duration {
                scn.duration = d;
            }
            if let Some(d) = dt {
                scn.dt = d;
            }
            let plugin = plugin
                .map(|p| neurotrack::plugin::Plugin::load(&p))
                .transpose()?;
            let kind = match controller {
                Some(name) => parse_controller(&name)?,
                None => scn.controller,
            };
            let label = plugin.as_ref().map_or(kind.as_str(), |p| p.name());
            let out = out.unwrap_or_else(|| default_run_out(&scn.name, label, design.as_deref()));
            // Validate first (the step count in O(1), then the scenario), prepare the folder
            // (locked, foreign files refused) before simulating, write the set after.
            neurotrack::check_steps(&scn)?;
            let checked = scn.check()?;
            let dir = neurotrack::output::OutputDir::prepare(
                &out,
                neurotrack::output::Command::Run,
                force,
            )?;
            let bar = progress::Bar::steps();
            let opts = RunOptions {
                keep_series: true,
                progress: &bar,
            };
            let result = match &plugin {
                Some(p) => neurotrack::run_user(&scn, p.name(), p.controller(), opts)?,
                None => neurotrack::run_checked(&scn, &checked, kind, opts)?,
            };
            for w in &result.warnings {
                eprintln!("warning: {w}");
            }
            neurotrack::output::write_run_into(&dir, &result, Some(&progress::cancel_token()))?;
            drop(dir);
            let m = &result.metrics;
            let fmt = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.4e}"));
            println!(
                "{} / {}: status {}, rms_e {} over [{}, {}] s, max_e {}, final_e {}",
                result.preset,
                result.controller,
                result.status,
                fmt(m.rms_e),
                result.window[0],
                result.window[1],
                fmt(m.max_e),
                fmt(m.final_e)
            );
            if let Some(msg) = &result.message {
                println!("diagnosis: {msg}");
            }
            println!(
                "wrote {}/timeseries.csv and {}/metrics.json",
                out.display(),
                out.display()
            );
            Ok(if result.status.is_ok() {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(4)
            })
        }
        Command::Paper {
            out,
            duration,
            force,
            robot,
        } => {
            let opts = neurotrack::PaperOptions {
                duration,
                force,
                robot,
                cancel: Some(progress::cancel_token()),
            };
            let started = std::time::Instant::now();
            let outcome = neurotrack::design::paper_with_design(&out, &opts)?;
            for r in &outcome.runs {
                let rms = r
                    .run
                    .metrics
                    .rms_e
                    .map_or("-".into(), |v| format!("{v:.4e}"));
                println!("{:<20} status {:<17} rms_e {rms}", r.label, r.run.status);
            }
            println!("findings:");
            for f in &outcome.findings {
                println!("- {f}");
            }
            println!(
                "wrote {}/report.html, metrics.json, metrics.md and fig2-fig7 (.svg, .png) in {:.2} s",
                out.display(),
                started.elapsed().as_secs_f64()
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::Compare {
            source,
            controllers,
            duration,
            out,
            force,
            plugin,
        } => {
            let scn = source.load_for(duration)?;
            let kinds = match controllers {
                Some(names) => parse_controllers(&names)?,
                None => neurotrack::default_controllers(),
            };
            let mut entries: Vec<neurotrack::CompareEntry> = kinds
                .into_iter()
                .map(neurotrack::CompareEntry::Builtin)
                .collect();
            for p in &plugin {
                let p = neurotrack::plugin::Plugin::load(p)?;
                let name = p.name().to_string();
                entries.push(neurotrack::CompareEntry::User(
                    name,
                    Box::new(p.controller()),
                ));
            }
            let runs = neurotrack::compare_all(
                &scn,
                entries,
                &out,
                force,
                Some(&progress::cancel_token()),
            )?;
            for r in &runs {
                let rms = r.metrics.rms_e.map_or("-".into(), |v| format!("{v:.4e}"));
                let tv = r
                    .metrics
                    .tv_omega_per_s
                    .map_or("-".into(), |v| format!("{v:.3e}"));
                println!(
                    "{:<16} status {:<17} rms_e {rms:<11} tv_omega_per_s {tv}",
                    r.controller, r.status
                );
            }
            println!(
                "wrote {}/metrics.json, metrics.md and compare_*.svg/png",
                out.display()
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::RobotCheck {
            source,
            controllers,
            duration,
            out,
            force,
        } => {
            let scn = source.load_for(duration)?;
            let controllers = controllers.map(|n| parse_controllers(&n)).transpose()?;
            let opts = neurotrack::RobotCheckOptions {
                controllers,
                force,
                cancel: Some(progress::cancel_token()),
            };
            let started = std::time::Instant::now();
            let check = neurotrack::robot_check(&scn, &out, &opts)?;
            let ts = &check.time_scale;
            println!(
                "robot {}: the time-scaled reference is slowed down by {} (time_scale {}), set by {}",
                check.robot, ts.factor, ts.time_scale, ts.limit
            );
            let ok = check
                .verdicts
                .iter()
                .filter(|v| v.status == neurotrack::RunStatus::Ok)
                .count();
            println!(
                "{ok} of {} runs ok; wrote {}/verdicts.json, verdicts.md, robot_check_rms_e.svg/png and report.html in {:.1} s",
                check.verdicts.len(),
                out.display(),
                started.elapsed().as_secs_f64()
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::Falsify { config, out, force } => {
            let spec = neurotrack::falsify::FalsifySpec::from_file(&config)?;
            let opts = neurotrack::falsify::FalsifyOptions {
                force,
                cancel: Some(progress::cancel_token()),
            };
            let started = std::time::Instant::now();
            let f = neurotrack::falsify::falsify(&spec, &out, &opts)?;
            for s in &f.controllers {
                let w = s.worst.as_ref();
                println!(
                    "{}: {} runs, smallest margin {} ({}){}",
                    s.controller,
                    s.evaluations,
                    w.and_then(|w| w.min_margin)
                        .map_or("none".into(), |m| format!("{m:.4e}")),
                    w.map_or("-", |w| w.status.as_str()),
                    match s.first_violation {
                        Some(k) => format!("; a requirement broken first at run {}", k + 1),
                        None => "; no requirement broken".into(),
                    }
                );
            }
            println!(
                "wrote {}/search.csv, falsify.json, worst.toml, report.html in {:.1} s",
                out.display(),
                started.elapsed().as_secs_f64()
            );
            Ok(if f.violated {
                ExitCode::from(5)
            } else {
                ExitCode::SUCCESS
            })
        }
        Command::Design { source, json } => {
            let scn = source.load()?;
            let d = neurotrack::design::design(&scn)?;
            // Notes go to stderr so that stdout is the JSON alone (`--json`) or the text.
            for n in &d.notes {
                eprintln!("note: {n}");
            }
            if json {
                println!(
                    "{}",
                    serde_json::to_string_pretty(&d.json).unwrap_or_default()
                );
            } else {
                print!("{}", neurotrack::design::text(&d));
            }
            if let Some(f) = &d.failure {
                eprintln!("error: {f}");
                return Ok(ExitCode::from(exit_code(&f.to_error())));
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Sweep {
            config,
            out,
            shard,
            shards,
            jobs,
            lanes,
            lane_math,
            force,
            robot,
            plugin,
        } => {
            use neurotrack::output::{Command as Out, OutputDir};
            let users = plugin
                .iter()
                .map(|p| {
                    let p = neurotrack::plugin::Plugin::load(p)?;
                    Ok(neurotrack::sweep::SweepUser {
                        label: p.name().to_string(),
                        factory: Box::new(move |_: &Scenario| {
                            Box::new(p.controller()) as Box<dyn neurotrack::UserController>
                        }),
                    })
                })
                .collect::<neurotrack::Result<Vec<_>>>()?;
            use neurotrack::sweep::{parse_shard, run_sweep, shard_from_env, write_outputs_into};
            let lanes = neurotrack::sweep::LaneWidth::from_count(lanes, "--lanes")?;
            let lane_math = neurotrack::sweep::LaneMath::from_name(&lane_math, "--lane-math")?;
            let spec =
                neurotrack::sweep::SweepSpec::from_file_with_robot(&config, robot.as_deref())?;
            let shard = match (shard, shards) {
                (Some(s), _) => Some(parse_shard(&s)?),
                (None, Some(n)) => Some(shard_from_env(n)?),
                (None, None) => None,
            };
            let out = out.unwrap_or_else(|| {
                let base = PathBuf::from("out").join(spec.name());
                match shard {
                    Some((i, n)) => base.join(format!("shard-{i}-of-{n}")),
                    None => base,
                }
            });
            // Validate first (counts against the cap per process), then prepare the folder
            // (locked, foreign files refused) before running, write the set after.
            if let Some(w) = spec.check_runs(shard.unwrap_or((0, 1)))? {
                eprintln!("warning: {w}");
            }
            let threads = neurotrack::sweep::sweep_threads(&spec, shard.unwrap_or((0, 1)), jobs)?;
            if jobs.is_some() && threads.lowered() {
                eprintln!("note: --jobs: {threads}");
            }
            let dir = OutputDir::prepare(&out, Out::Sweep, force)?;
            let started = std::time::Instant::now();
            let bar = progress::Bar::runs();
            let outcome = run_sweep(
                &spec,
                &neurotrack::sweep::SweepOptions {
                    jobs: Some(threads.threads),
                    shard,
                    progress: &bar,
                    lanes,
                    lane_math,
                    kernel: None,
                    users: &users,
                },
            )?;
            write_outputs_into(&dir, &outcome, Some(&progress::cancel_token()))?;
            drop(dir);
            print!("{}", outcome.summary_md());
            println!(
                "{} runs in {:.1} s; wrote {}/runs.csv, summary.json, summary.md, sweep.json",
                outcome.rows.len(),
                started.elapsed().as_secs_f64(),
                out.display()
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::Merge { dirs, out, force } => {
            let dir = neurotrack::output::OutputDir::prepare(
                &out,
                neurotrack::output::Command::Merge,
                force,
            )?;
            let outcome =
                neurotrack::sweep::merge_into(&dirs, &dir, Some(&progress::cancel_token()))?;
            drop(dir);
            print!("{}", outcome.summary_md());
            println!("merged {} shards into {}", dirs.len(), out.display());
            Ok(ExitCode::SUCCESS)
        }
        Command::Presets { show } => {
            if let Some(name) = show {
                let scn = Scenario::preset(&name)?;
                print!("{}", scn.to_toml_documented());
                return Ok(ExitCode::SUCCESS);
            }
            println!("presets:");
            for (name, _) in PRESETS {
                let scn = Scenario::preset(name)?;
                println!("  {name:<18} {}", scn.description);
            }
            println!("controllers:");
            for kind in ControllerKind::ALL {
                println!("  {:<18} {}", kind.as_str(), kind.description());
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}
