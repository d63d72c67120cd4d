//! `myofmu optimize kick`: the time-optimal kick (once, or again and again as the leg tires),
//! and `myofmu optimize press`: the minimal-effort press of the clutch pedal, by direct
//! collocation of the leg's dynamics (myofmu-optimize), into OpenSim Storage files and a
//! figure.
use myofmu::fatigue::FatigueModel;
use myofmu::model::{Model, PELVIS_DOF};
use myofmu::muscle::TendonModel;
use myofmu_opensim::storage::Storage;
use myofmu_optimize::collocation::Trajectory;
use myofmu_optimize::kick::{self, Kick, KickProblem, Target};
use myofmu_optimize::press;
use myofmu_optimize::repeat::{self, RepeatSettings, RepeatedKick};
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct OptimizeArgs {
    #[command(subcommand)]
    problem: Problem,
}

#[derive(clap::Subcommand, Debug)]
enum Problem {
    /// The time-optimal kick (paper 002) from paper 000's start, hip flexion and knee free
    ///
    /// From rest at hip extension 15 degrees and knee flexion 40 degrees (python/myofmu_tools/experiments/kick.py's
    /// start), the muscles relaxed, reach the target in the least time: by default the ankle
    /// joint centre 0.6 m above its start (the greedy kick of paper 000 reaches it too), or a
    /// posture. Writes DIR/kick_states.sto, DIR/kick_controls.sto and DIR/kick.svg; prints
    /// `t_f = <seconds> s` with the final posture, the program's size, iterations and time.
    Kick(KickArgs),
    /// The minimal-effort press of the clutch pedal: the foot on the pad moves the pedal
    /// through its travel against its spring in a given time
    ///
    /// The seated driver of python/myofmu_tools/pedal/clutch_motion.py (pelvis on the seat,
    /// the ball of the foot on the pedal, the foot rolling on the pad) presses the pedal from
    /// held at rest to held at full travel in the given time with the least integral of the
    /// squared excitations. Writes DIR/press_states.sto, DIR/press_controls.sto and
    /// DIR/press.svg; prints `effort = <s>` with the final travel, the program's size,
    /// iterations and time.
    Press(PressArgs),
}

#[derive(clap::Args, Debug)]
struct PressArgs {
    /// Collocation nodes
    #[arg(long, default_value_t = 20, value_name = "N")]
    nodes: usize,
    /// Time to press the pedal fully (s)
    #[arg(long, default_value_t = 1.0, value_name = "T")]
    duration: f64,
    /// Pedal travel (m)
    #[arg(long, default_value_t = 0.150, value_name = "M")]
    travel: f64,
    /// Spring stiffness (N/m)
    #[arg(long, default_value_t = 600.0, value_name = "K")]
    stiffness: f64,
    /// Spring force with the pedal released (N)
    #[arg(long, default_value_t = 30.0, value_name = "F")]
    preload: f64,
    /// IPOPT's iteration limit (per smoothing stage)
    #[arg(long, default_value_t = 1000, value_name = "K")]
    iterations: u32,
    /// The pedal only moves forward (by default the least-effort press may ride the leg and
    /// spring's oscillation, out and back)
    #[arg(long)]
    forward_only: bool,
    /// The output directory
    #[arg(short = 'o', long = "output", value_name = "DIR")]
    out: PathBuf,
}

#[derive(clap::Args, Debug)]
struct KickArgs {
    /// Collocation nodes
    #[arg(long, default_value_t = 30, value_name = "N")]
    nodes: usize,
    /// 0 rigid tendon, 1 compliant (the fiber lengths are states)
    #[arg(long, default_value_t = 0, value_name = "0|1")]
    tendon: u8,
    /// The target: the ankle this high above its start (m)
    #[arg(
        long,
        value_name = "M",
        conflicts_with = "posture",
        allow_hyphen_values = true
    )]
    height: Option<f64>,
    /// The target: hip flexion and knee angle (degrees, the model's signs: knee negative in
    /// flexion), e.g. 90,0 for paper 000's kicked posture
    #[arg(long, value_name = "HIP,KNEE", allow_hyphen_values = true)]
    posture: Option<String>,
    /// The optimiser's blending of the activation dynamics' switch, stage by stage, each
    /// solve from the last (0: Thelen's exact switch, which stalls IPOPT)
    #[arg(long, default_value = "50,500", value_name = "B,...")]
    smoothing: String,
    /// IPOPT's iteration limit
    #[arg(long, default_value_t = 3000, value_name = "K")]
    iterations: u32,
    /// Kicks back to back, the fatigue carried from kick to kick (paper 000's protocol);
    /// writes DIR/kick_repeat.csv and DIR/kick_repeat.svg beside the first kick's files
    #[arg(long, default_value_t = 1, value_name = "K")]
    repeat: usize,
    /// The fatigue model of the repeated kicks: 1 Giat pH (paper 000), 2 three-compartment
    #[arg(long, default_value_t = 1, value_name = "M")]
    fatigue_model: i32,
    /// Seconds of fatigue per second of kick (1: the published rates)
    #[arg(long, default_value_t = 1.0, value_name = "C")]
    fatigue_clock: f64,
    /// Rest between the repeated kicks (s)
    #[arg(
        long,
        default_value_t = 0.0,
        value_name = "S",
        allow_hyphen_values = true
    )]
    rest: f64,
    /// The output directory
    #[arg(short = 'o', long = "output", value_name = "DIR")]
    out: PathBuf,
}

pub fn optimize(a: OptimizeArgs) -> Result<(), String> {
    match a.problem {
        Problem::Kick(k) => kick_command(k),
        Problem::Press(p) => press_command(p),
    }
}

fn kick_command(a: KickArgs) -> Result<(), String> {
    if a.nodes < 3 {
        return Err(format!("--nodes {}: at least 3", a.nodes));
    }
    if a.repeat == 0 {
        return Err("--repeat 0: at least 1 kick".into());
    }
    let target = match (&a.height, &a.posture) {
        (Some(h), _) => Target::AnkleHeight(*h),
        (None, Some(p)) => {
            let v: Vec<f64> = p
                .split(',')
                .map(|s| s.trim().parse::<f64>().map(f64::to_radians))
                .collect::<Result<_, _>>()
                .map_err(|e| format!("--posture {p}: {e}"))?;
            match v[..] {
                [hip, knee] => Target::Posture([hip, knee]),
                _ => return Err(format!("--posture {p}: two angles, HIP,KNEE")),
            }
        }
        (None, None) => Target::AnkleHeight(kick::DEFAULT_HEIGHT),
    };
    let tendon = match a.tendon {
        0 => TendonModel::Rigid,
        1 => TendonModel::Compliant,
        t => return Err(format!("--tendon {t}: 0 (rigid) or 1 (compliant)")),
    };
    let smoothing = a
        .smoothing
        .split(',')
        .map(|s| match s.trim().parse::<f64>() {
            Ok(0.0) => Ok(None),
            Ok(b) if b > 0.0 && b.is_finite() => Ok(Some(b)),
            _ => Err(format!(
                "--smoothing {}: blendings > 0, or 0 for none",
                a.smoothing
            )),
        })
        .collect::<Result<Vec<_>, _>>()?;
    let model = Model::from_json(myofmu::fmu::EMBEDDED_MODEL)?;
    let p = KickProblem {
        smoothing,
        nodes: a.nodes,
        tendon,
        target,
        max_iterations: a.iterations,
        ..KickProblem::default()
    };
    std::fs::create_dir_all(&a.out).map_err(|e| format!("{}: {e}", a.out.display()))?;
    let series = if a.repeat > 1 {
        Some(repeat_command(&model, &p, &a)?)
    } else {
        None
    };
    let k = match &series {
        Some(s) => s[0].kick.clone(),
        None => kick::optimize(&model, &p)?,
    };
    let leg = kick::kick_leg(&model, tendon).map_err(|e| e.0)?;
    write(
        &a.out.join("kick_states.sto"),
        &states(
            &model,
            "kick_states",
            &k.driven,
            &[],
            kick_rows(&model, &leg, &k),
        ),
        "optimal kick: states",
    )?;
    write(
        &a.out.join("kick_controls.sto"),
        &controls(&model, "kick_controls", &k.driven, &k.trajectory),
        "optimal kick: excitations, linear between the rows",
    )?;
    let svg = a.out.join("kick.svg");
    std::fs::write(
        &svg,
        figure(&model, &k.driven, &k.trajectory, &kick_panel(&k)),
    )
    .map_err(|e| format!("{}: {e}", svg.display()))?;
    println!("{k}");
    eprintln!(
        "wrote {}/kick_states.sto, kick_controls.sto, kick.svg",
        a.out.display()
    );
    if let Some(s) = &series {
        return match s.last() {
            Some(r) if !r.kick.status.is_acceptable() => Err(format!(
                "kick {} ended with {:?}{}",
                r.number,
                r.kick.status,
                if r.kick.status == myofmu_optimize::Status::InfeasibleProblemDetected {
                    ": the tired leg no longer reaches the target"
                } else {
                    ""
                }
            )),
            _ => Ok(()),
        };
    }
    if k.status.is_acceptable() {
        Ok(())
    } else {
        Err(format!(
            "IPOPT ended with {:?}: the trajectory written is its last iterate",
            k.status
        ))
    }
}

/// The repeated kicks: one line each as they end, then DIR/kick_repeat.csv and .svg.
fn repeat_command(
    model: &Model,
    p: &KickProblem,
    a: &KickArgs,
) -> Result<Vec<RepeatedKick>, String> {
    let settings = RepeatSettings {
        kicks: a.repeat,
        fatigue_model: FatigueModel::try_from(a.fatigue_model)
            .map_err(|e| format!("--fatigue-model: {e}"))?,
        clock: a.fatigue_clock,
        rest: a.rest,
        ..RepeatSettings::default()
    };
    let iliacus = model.muscles.iter().position(|m| m.name == "iliacus_r");
    let series = repeat::repeat(model, p, &settings, |r| {
        println!(
            "kick {}: t_f = {:.4} s, ankle +{:.4} m, iliacus_r scale {:.4}; {:?} ({:?} start), {} iterations, {:.2} s",
            r.number,
            r.kick.final_time,
            r.kick.ankle_height,
            iliacus.map_or(f64::NAN, |m| r.scale_of(m)),
            r.kick.status,
            r.start,
            r.kick.iterations,
            r.kick.solve_time.as_secs_f64()
        )
    })?;
    let mut csv = String::from(
        "kick,t_f,hip_flexion_r,knee_angle_r,ankle_height,status,start,iterations,solve_time,scale_mean,scale_min,scale_iliacus_r\n",
    );
    for r in &series {
        let mean = r.scale.iter().sum::<f64>() / r.scale.len() as f64;
        let min = r.scale.iter().cloned().fold(f64::INFINITY, f64::min);
        csv.push_str(&format!(
            "{},{},{},{},{},{:?},{:?},{},{},{},{},{}\n",
            r.number,
            r.kick.final_time,
            r.kick.final_posture[0],
            r.kick.final_posture[1],
            r.kick.ankle_height,
            r.kick.status,
            r.start,
            r.kick.iterations,
            r.kick.solve_time.as_secs_f64(),
            mean,
            min,
            iliacus.map_or(f64::NAN, |m| r.scale_of(m))
        ));
    }
    let path = a.out.join("kick_repeat.csv");
    std::fs::write(&path, csv).map_err(|e| format!("{}: {e}", path.display()))?;
    let path = a.out.join("kick_repeat.svg");
    std::fs::write(&path, repeat_figure(&series))
        .map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(series)
}

/// t_f (above) and the driven muscles' mean and least force scale (below) against the kick.
fn repeat_figure(series: &[RepeatedKick]) -> String {
    use std::fmt::Write;
    let (w, h, pad) = (720.0, 220.0, 50.0);
    let n = series.len().max(2) as f64;
    let xs = |k: usize| pad + (w - 2.0 * pad) * (k as f64 - 1.0) / (n - 1.0);
    let done: Vec<&RepeatedKick> = series
        .iter()
        .filter(|r| r.kick.status.is_acceptable())
        .collect();
    let tf: Vec<f64> = done.iter().map(|r| r.kick.final_time).collect();
    let (lo, hi) = (
        tf.iter().cloned().fold(f64::INFINITY, f64::min) * 0.95,
        tf.iter().cloned().fold(0.0, f64::max) * 1.05,
    );
    let ys = |v: f64, y0: f64, lo: f64, hi: f64| {
        y0 + 20.0 + (h - 40.0) * (1.0 - (v - lo) / (hi - lo).max(1e-9))
    };
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<svg xmlns='http://www.w3.org/2000/svg' width='{w}' height='{}' font-family='sans-serif' font-size='12'>",
        2.0 * h + 40.0
    );
    let line = |s: &mut String, pts: Vec<String>, colour: &str| {
        let _ = writeln!(
            s,
            "<polyline fill='none' stroke='{colour}' stroke-width='2' points='{}'/>",
            pts.join(" ")
        );
    };
    for (y0, title) in [
        (0.0, format!("t_f (s), {lo:.3} to {hi:.3}")),
        (
            h,
            "force scale of the driven muscles: mean (blue), least (red), 0 to 1".into(),
        ),
    ] {
        let _ = writeln!(
            s,
            "<rect x='{pad}' y='{}' width='{}' height='{}' fill='none' stroke='#444'/><text x='{pad}' y='{}'>{title}</text>",
            y0 + 20.0,
            w - 2.0 * pad,
            h - 40.0,
            y0 + 15.0
        );
    }
    line(
        &mut s,
        done.iter()
            .map(|r| {
                format!(
                    "{:.1},{:.1}",
                    xs(r.number),
                    ys(r.kick.final_time, 0.0, lo, hi)
                )
            })
            .collect(),
        "#000",
    );
    let mean = |r: &RepeatedKick| r.scale.iter().sum::<f64>() / r.scale.len() as f64;
    let min = |r: &RepeatedKick| r.scale.iter().cloned().fold(f64::INFINITY, f64::min);
    line(
        &mut s,
        series
            .iter()
            .map(|r| format!("{:.1},{:.1}", xs(r.number), ys(mean(r), h, 0.0, 1.0)))
            .collect(),
        "#1f77b4",
    );
    line(
        &mut s,
        series
            .iter()
            .map(|r| format!("{:.1},{:.1}", xs(r.number), ys(min(r), h, 0.0, 1.0)))
            .collect(),
        "#d62728",
    );
    let _ = writeln!(
        s,
        "<text x='{pad}' y='{}'>kick, 1 to {}</text>\n</svg>",
        2.0 * h + 30.0,
        series.len()
    );
    s
}

fn press_command(a: PressArgs) -> Result<(), String> {
    if a.nodes < 3 {
        return Err(format!("--nodes {}: at least 3", a.nodes));
    }
    for (name, v, positive) in [
        ("--duration", a.duration, true),
        ("--travel", a.travel, true),
        ("--stiffness", a.stiffness, false),
        ("--preload", a.preload, false),
    ] {
        if !v.is_finite() || v < 0.0 || (positive && v == 0.0) {
            let what = if positive { "> 0" } else { ">= 0" };
            return Err(format!("{name} {v}: {what}"));
        }
    }
    let model = Model::from_json(myofmu::fmu::EMBEDDED_MODEL)?;
    let setup = press::PressSetup {
        duration: a.duration,
        travel: a.travel,
        stiffness: a.stiffness,
        preload: a.preload,
        ..press::PressSetup::default()
    };
    let p = press::PressProblem {
        nodes: a.nodes,
        setup: setup.clone(),
        max_iterations: a.iterations,
        forward_only: a.forward_only,
        ..press::PressProblem::default()
    };
    let r = press::optimize(&model, &p)?;
    std::fs::create_dir_all(&a.out).map_err(|e| format!("{}: {e}", a.out.display()))?;
    let (mut leg, _, _) = press::press_leg(&model, &setup)?;
    let rows = press_rows(&mut leg, &r.trajectory)?;
    write(
        &a.out.join("press_states.sto"),
        &states(
            &model,
            "press_states",
            &r.driven,
            &["pedal.travel", "pedal.speed"],
            rows,
        ),
        "minimal-effort press: states",
    )?;
    write(
        &a.out.join("press_controls.sto"),
        &controls(&model, "press_controls", &r.driven, &r.trajectory),
        "minimal-effort press: excitations, linear between the rows",
    )?;
    let svg = a.out.join("press.svg");
    std::fs::write(
        &svg,
        figure(&model, &r.driven, &r.trajectory, &press_panel(&r)),
    )
    .map_err(|e| format!("{}: {e}", svg.display()))?;
    println!(
        "effort = {:.6} s: travel {:.5} m at {:.3} s (speed {:.1e} m/s); {:?}; \
         {} variables, {} constraints, {} Jacobian nonzeros, {} iterations, {:.2} s",
        r.effort,
        r.final_travel,
        r.trajectory.final_time(),
        r.final_speed,
        r.status,
        r.variables,
        r.constraints,
        r.jacobian_nonzeros,
        r.iterations,
        r.solve_time.as_secs_f64()
    );
    eprintln!(
        "wrote {}/press_states.sto, press_controls.sto, press.svg",
        a.out.display()
    );
    if r.status.is_acceptable() {
        Ok(())
    } else {
        Err(format!(
            "IPOPT ended with {:?}: the trajectory written is its last iterate",
            r.status
        ))
    }
}

/// The press's rows: the leg posture from the foot-contact IK at each travel.
fn press_rows(leg: &mut press::PressLeg, t: &Trajectory) -> Result<Vec<StateRow>, String> {
    t.samples()
        .into_iter()
        .map(|(time, x)| {
            let (q, qd) = leg
                .leg_state(x[0], x[1])
                .ok_or_else(|| format!("the pedal at {} m is out of reach", x[0]))?;
            Ok(StateRow {
                time,
                q,
                qd,
                activation: x[2..].to_vec(),
                extra: vec![x[0], x[1]],
            })
        })
        .collect()
}

/// The press's panel: the pedal travel (mm).
fn press_panel(r: &press::Press) -> Panel {
    let line = r
        .trajectory
        .samples()
        .iter()
        .map(|(time, x)| (*time, 1e3 * x[0]))
        .collect();
    Panel {
        title: format!(
            "pedal travel (mm); effort {:.5} s, {:.1} mm at {:.3} s",
            r.effort,
            1e3 * r.final_travel,
            r.trajectory.final_time()
        ),
        lo: 0.0,
        hi: (1e3 * r.final_travel * 1.1).max(1.0),
        unit: " mm",
        lines: vec![("#1f77b4", line)],
    }
}

fn write(path: &Path, s: &Storage, description: &str) -> Result<(), String> {
    std::fs::write(path, s.to_text(description)).map_err(|e| format!("{}: {e}", path.display()))
}

/// One row of a states file: every leg coordinate's value and speed, the driven muscles'
/// activations (in the order of `driven`), then the problem's own columns.
struct StateRow {
    time: f64,
    q: Vec<f64>,
    qd: Vec<f64>,
    activation: Vec<f64>,
    extra: Vec<f64>,
}

/// time; `q.<coord>`, `qd.<coord>` of every leg coordinate; `activation.<muscle>` of every
/// muscle (those not driven at their minimum, as they start); then `extra`'s columns.
fn states(
    model: &Model,
    name: &str,
    driven: &[usize],
    extra: &[&str],
    rows: Vec<StateRow>,
) -> Storage {
    let legc = &model.coordinates[PELVIS_DOF..];
    let mut labels = vec!["time".to_string()];
    labels.extend(legc.iter().map(|c| format!("q.{}", c.name)));
    labels.extend(legc.iter().map(|c| format!("qd.{}", c.name)));
    labels.extend(
        model
            .muscles
            .iter()
            .map(|m| format!("activation.{}", m.name)),
    );
    labels.extend(extra.iter().map(|e| e.to_string()));
    let thelen = model.thelen_models();
    let rows = rows
        .into_iter()
        .map(|row| {
            let mut r = vec![row.time];
            r.extend(row.q);
            r.extend(row.qd);
            for (i, th) in thelen.iter().enumerate() {
                r.push(match driven.iter().position(|&d| d == i) {
                    Some(j) => row.activation[j],
                    None => th.minimum_activation,
                });
            }
            r.extend(row.extra);
            r
        })
        .collect();
    Storage {
        name: name.into(),
        labels,
        rows,
        ..Storage::default()
    }
}

/// The kick's rows: the free coordinates from the state, the others at 0.
fn kick_rows(model: &Model, leg: &myofmu_optimize::FreeLeg, k: &Kick) -> Vec<StateRow> {
    let nl = model.n_leg();
    let (nf, a0, nm) = (leg.n_free(), leg.activation_start(), leg.n_muscles());
    k.trajectory
        .samples()
        .into_iter()
        .map(|(time, x)| {
            let (mut q, mut qd) = (vec![0.0; nl], vec![0.0; nl]);
            for (j, &c) in leg.free().iter().enumerate() {
                q[c] = x[j];
                qd[c] = x[nf + j];
            }
            StateRow {
                time,
                q,
                qd,
                activation: x[a0..a0 + nm].to_vec(),
                extra: Vec::new(),
            }
        })
        .collect()
}

/// time; `excitation.<muscle>` of every muscle at the nodes (those not driven at 0.01).
fn controls(model: &Model, name: &str, driven: &[usize], t: &Trajectory) -> Storage {
    let mut labels = vec!["time".to_string()];
    labels.extend(
        model
            .muscles
            .iter()
            .map(|m| format!("excitation.{}", m.name)),
    );
    let rows = (0..t.time.len())
        .map(|n| {
            let u = t.control_at(n);
            let mut r = vec![t.time[n]];
            for i in 0..model.muscles.len() {
                r.push(match driven.iter().position(|&d| d == i) {
                    Some(j) => u[j],
                    None => 0.01,
                });
            }
            r
        })
        .collect();
    Storage {
        name: name.into(),
        labels,
        rows,
        ..Storage::default()
    }
}

/// The upper panel of a figure: its title, range and unit, and its lines `(colour,
/// [(time, value)])`.
struct Panel {
    title: String,
    lo: f64,
    hi: f64,
    unit: &'static str,
    lines: Vec<(&'static str, Vec<(f64, f64)>)>,
}

/// Paper 002's Figs. 10-11 as an SVG: the problem's own panel above (the kick's hip flexion
/// and knee angle), the driven muscles' excitations below.
fn figure(model: &Model, driven: &[usize], t: &Trajectory, upper: &Panel) -> String {
    use std::fmt::Write;
    let (w, h, pad) = (720.0, 260.0, 50.0);
    let tf = t.final_time().max(1e-9);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<svg xmlns='http://www.w3.org/2000/svg' width='{w}' height='{}' font-family='sans-serif' font-size='12'>",
        2.0 * h + 40.0
    );
    let panel = |s: &mut String, y0: f64, title: &str, lo: f64, hi: f64, unit: &str| {
        let _ = write!(
            s,
            "<rect x='{pad}' y='{}' width='{}' height='{}' fill='none' stroke='#444'/>\n\
             <text x='{pad}' y='{}'>{title}</text>\n\
             <text x='5' y='{}'>{hi:.0}{unit}</text><text x='5' y='{}'>{lo:.0}{unit}</text>\n",
            y0 + 20.0,
            w - 2.0 * pad,
            h - 40.0,
            y0 + 15.0,
            y0 + 30.0,
            y0 + h - 20.0
        );
    };
    let xs = |time: f64| pad + (w - 2.0 * pad) * time / tf;
    let (lo, hi) = (upper.lo, upper.hi);
    panel(&mut s, 0.0, &upper.title, lo, hi, upper.unit);
    let ys =
        |v: f64, y0: f64, lo: f64, hi: f64| y0 + 20.0 + (h - 40.0) * (1.0 - (v - lo) / (hi - lo));
    for (colour, line) in &upper.lines {
        let pts: Vec<String> = line
            .iter()
            .map(|(time, v)| format!("{:.1},{:.1}", xs(*time), ys(*v, 0.0, lo, hi)))
            .collect();
        let _ = writeln!(
            s,
            "<polyline fill='none' stroke='{colour}' stroke-width='2' points='{}'/>",
            pts.join(" ")
        );
    }
    // Excitations.
    panel(&mut s, h, "excitations of the driven muscles", 0.0, 1.0, "");
    for (j, &m) in driven.iter().enumerate() {
        let hue = 360.0 * j as f64 / driven.len() as f64;
        let pts: Vec<String> = (0..t.time.len())
            .map(|n| {
                format!(
                    "{:.1},{:.1}",
                    xs(t.time[n]),
                    ys(t.control_at(n)[j], h, 0.0, 1.0)
                )
            })
            .collect();
        let _ = writeln!(
            s,
            "<polyline fill='none' stroke='hsl({hue:.0},70%,45%)' stroke-width='1' points='{}'>\
             <title>{}</title></polyline>",
            pts.join(" "),
            model.muscles[m].name
        );
    }
    let _ = writeln!(
        s,
        "<text x='{pad}' y='{}'>time (s), 0 to {tf:.3}</text>\n</svg>",
        2.0 * h + 30.0
    );
    s
}

/// The kick's panel: hip flexion (blue) and knee angle (red), degrees.
fn kick_panel(k: &Kick) -> Panel {
    let samples = k.trajectory.samples();
    let line = |j: usize| {
        samples
            .iter()
            .map(|(time, x)| (*time, x[j].to_degrees()))
            .collect()
    };
    Panel {
        title: format!(
            "hip flexion (blue), knee angle (red); t_f = {:.3} s",
            k.final_time
        ),
        lo: -60.0,
        hi: 120.0,
        unit: "°",
        lines: vec![("#1f77b4", line(0)), ("#d62728", line(1))],
    }
}
