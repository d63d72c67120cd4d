//! `myofmu` command line: import OpenSim models into the project's own format; scale one to a
//! subject; run the FMU over OpenSim's motion files into OpenSim's result files; describe the
//! FMU's interface.
use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

mod optimize;
mod run;

/// `myofmu`: its subcommands, and `--version` (which says more than a version).
#[derive(Parser, Debug)]
#[command(
    name = "myofmu",
    about = "A human leg (OpenSim gait2392) as an FMI 2.0 co-simulation FMU: import and scale \
             OpenSim models, run the FMU over OpenSim's motion files, describe its interface",
    disable_version_flag = true,
    arg_required_else_help = true,
    after_help = "`myofmu <COMMAND> --help` gives a command's arguments.",
    args_override_self = true
)]
pub struct Cli {
    /// The version, the interface, and the built-in model with the GUID of its FMU
    #[arg(short = 'V', long)]
    version: bool,
    #[command(subcommand)]
    command: Option<Sub>,
}

#[derive(Subcommand, Debug)]
enum Sub {
    /// Import one leg of an OpenSim model (.osim) into the project's own format
    #[command(args_override_self = true)]
    Import {
        /// The OpenSim model (OpenSim 4, or 2.x/3.x)
        #[arg(value_name = "model.osim")]
        input: PathBuf,
        /// The leg
        #[arg(
            long,
            value_name = "r|l",
            default_value = "r",
            allow_hyphen_values = true
        )]
        side: String,
        /// The model file to write
        #[arg(
            short = 'o',
            long = "output",
            value_name = "out.json",
            allow_hyphen_values = true
        )]
        out: PathBuf,
    },
    /// Scale a model to a subject, as OpenSim's ScaleTool
    ///
    /// A subject's model from factors per segment (along the body's x, y, z) and the whole
    /// body's mass, as OpenSim's ScaleTool with manual factors and "preserve mass
    /// distribution".
    #[command(
        args_override_self = true,
        after_help = "--all, --stature and the segments' factors apply in the order given: \
                      a later one overrides an earlier one for the segments both set."
    )]
    Scale(ScaleArgs),
    /// The FMU over an OpenSim motion, into OpenSim's result files
    Run(run::RunArgs),
    /// Optimal motions of the leg by direct collocation of its forward dynamics (IPOPT)
    Optimize(optimize::OptimizeArgs),
    /// Print the FMU's variables as a Markdown table
    Describe {
        /// A model file (default: the model data built into this binary)
        #[arg(value_name = "model.json")]
        model: Option<String>,
    },
}

#[derive(clap::Args, Debug)]
struct ScaleArgs {
    /// The model to scale (the project's own format)
    #[arg(value_name = "model.json")]
    input: PathBuf,
    /// The model file to write
    #[arg(
        short = 'o',
        long = "output",
        value_name = "out.json",
        allow_hyphen_values = true
    )]
    out: PathBuf,
    /// The whole body's mass (kg): every mass and inertia scaled by it over the model's
    #[arg(long, value_name = "KG", allow_hyphen_values = true)]
    mass: Option<f64>,
    /// Every factor M / 1.8 (the generic model's subject is 1.8 m tall)
    #[arg(long, value_name = "M", allow_hyphen_values = true)]
    stature: Option<f64>,
    /// Every segment by S
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    all: Option<f64>,
    /// The pelvis by S, or by SX,SY,SZ along its axes
    #[arg(long, value_name = "S|SX,SY,SZ", allow_hyphen_values = true)]
    pelvis: Option<String>,
    /// The femur, as --pelvis
    #[arg(long, value_name = "S|SX,SY,SZ", allow_hyphen_values = true)]
    femur: Option<String>,
    /// The tibia, as --pelvis
    #[arg(long, value_name = "S|SX,SY,SZ", allow_hyphen_values = true)]
    tibia: Option<String>,
    /// The talus, as --pelvis
    #[arg(long, value_name = "S|SX,SY,SZ", allow_hyphen_values = true)]
    talus: Option<String>,
    /// The calcaneus, as --pelvis
    #[arg(long, value_name = "S|SX,SY,SZ", allow_hyphen_values = true)]
    calcn: Option<String>,
    /// The toes, as --pelvis
    #[arg(long, value_name = "S|SX,SY,SZ", allow_hyphen_values = true)]
    toes: Option<String>,
    /// The scaled model's name
    #[arg(long, value_name = "NAME", allow_hyphen_values = true)]
    name: Option<String>,
}

fn import(input: &Path, side: &str, out: &Path) -> Result<(), String> {
    let model = myofmu_opensim::osim::import_file(input, side)?;
    std::fs::write(out, model.to_json()).map_err(|e| format!("{}: {e}", out.display()))?;
    eprintln!(
        "imported {} leg of {}: {} bodies, {} coordinates, {} muscles -> {}",
        side,
        input.display(),
        model.bodies.len(),
        model.coordinates.len(),
        model.muscles.len(),
        out.display()
    );
    Ok(())
}

/// `S` or `SX,SY,SZ`.
fn factors(arg: Option<&String>, flag: &str) -> Result<[f64; 3], String> {
    let a = arg.ok_or_else(|| format!("{flag} needs a factor or three (x,y,z)"))?;
    let v: Vec<f64> = a
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| format!("{flag} {a:?}: {e}"))?;
    match v[..] {
        [s] => Ok([s; 3]),
        [x, y, z] => Ok([x, y, z]),
        _ => Err(format!("{flag} {a:?}: one factor or three (x,y,z)")),
    }
}

/// `myofmu scale`; `m`: its matches, for the order of the factors given.
fn scale(a: ScaleArgs, m: &clap::ArgMatches) -> Result<(), String> {
    use myofmu_opensim::scale::{self, ScaleFactors, SEGMENTS};
    let (input, out, mass, name) = (a.input, a.out, a.mass, a.name);
    let segments = [a.pelvis, a.femur, a.tibia, a.talus, a.calcn, a.toes];
    // --all, --stature and the segments' factors in the order given (the last of each).
    let mut given: Vec<(usize, &str)> = ["all", "stature"]
        .into_iter()
        .chain(SEGMENTS)
        .filter_map(|id| Some((m.index_of(id)?, id)))
        .collect();
    given.sort();
    let mut f = ScaleFactors::uniform(1.0);
    for (_, id) in given {
        match id {
            "all" => f = ScaleFactors::uniform(a.all.expect("given")),
            "stature" => f = ScaleFactors::from_stature(a.stature.expect("given")),
            seg => {
                let k = SEGMENTS.iter().position(|x| *x == seg).expect("a segment");
                f.segments[k] = factors(segments[k].as_ref(), &format!("--{seg}"))?;
            }
        }
    }
    let model = myofmu::model::Model::load(&input)?;
    let mut scaled = scale::scaled(&model, &f, mass)?;
    if let Some(n) = name {
        scaled.name = n;
    }
    let list: Vec<String> = SEGMENTS
        .iter()
        .zip(&f.segments)
        .map(|(s, v)| format!("{s} {} {} {}", v[0], v[1], v[2]))
        .collect();
    scaled.credits = format!(
        "{} Scaled by `myofmu scale` (factors x y z: {}; whole-body mass {}).",
        scaled.credits,
        list.join(", "),
        match mass {
            Some(m) => format!("{m} kg"),
            None => "unchanged".into(),
        }
    );
    std::fs::write(&out, scaled.to_json()).map_err(|e| format!("{}: {e}", out.display()))?;
    eprintln!(
        "scaled {} ({}) -> {}: {}",
        input.display(),
        list.join(", "),
        out.display(),
        scaled.name
    );
    Ok(())
}

/// The variable table (names, value references, units, ranges, descriptions), for the README.
fn describe(model: Option<&str>) -> Result<(), String> {
    use myofmu::fmu::interface::{self, Spec};
    let (text, origin) = match model {
        None => (
            myofmu::fmu::EMBEDDED_MODEL.to_string(),
            "built-in model data".to_string(),
        ),
        Some(path) => (
            std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?,
            path.to_string(),
        ),
    };
    let spec = Spec::from_model_json(&text).map_err(|e| format!("{origin}: {e}"))?;
    let guid = interface::guid(&text)?;
    let text = format!(
        "Variables of `{}.fmu` for model `{}` ({origin}, GUID `{guid}`):\n\n{}",
        interface::MODEL_IDENTIFIER,
        spec.model_name,
        interface::markdown_table(&spec)
    );
    use std::io::Write;
    match std::io::stdout().lock().write_all(text.as_bytes()) {
        // Piped into `head`: not an error.
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(format!("stdout: {e}")),
        _ => Ok(()),
    }
}

fn version() {
    println!(
        "myofmu {} (interface {}; model {} from {}, FMU GUID {})",
        env!("CARGO_PKG_VERSION"),
        myofmu::fmu::interface::INTERFACE_VERSION,
        myofmu::fmu::embedded_spec().model_name,
        myofmu::fmu::MODEL_FILE,
        myofmu::fmu::GUID
    );
}

/// Help and usage on stdout with exit code 0 when asked for (`--help`, `-h`, `help`); any
/// error on stderr with exit code 2, a usage error as clap gives it, a failure of the
/// command as `myofmu: <message>`.
fn main() -> ExitCode {
    let mut args: Vec<String> = std::env::args().collect();
    // `myofmu run`'s FMU parameters are any other `--<name> VALUE`: taken out before clap
    // reads the options it knows.
    let mut params = vec![];
    if args.get(1).map(String::as_str) == Some("run") {
        match run::split_parameters(&args[2..]) {
            Ok((rest, p)) => {
                args.truncate(2);
                args.extend(rest);
                params = p;
            }
            Err(e) => {
                eprintln!("myofmu run: {e}");
                return ExitCode::from(2);
            }
        }
    }
    let matches = Cli::command()
        .try_get_matches_from(&args)
        .and_then(|m| Ok((Cli::from_arg_matches(&m)?, m)));
    let (cli, matches) = match matches {
        Ok(x) => x,
        // Help is printed on stdout with exit code 0, a usage error on stderr with 2.
        Err(e) => e.exit(),
    };
    let result = match cli.command {
        _ if cli.version => {
            version();
            Ok(())
        }
        Some(Sub::Import { input, side, out }) => import(&input, &side, &out),
        Some(Sub::Describe { model }) => describe(model.as_deref()),
        Some(Sub::Scale(a)) => scale(
            a,
            matches
                .subcommand_matches("scale")
                .expect("the scale subcommand's matches"),
        ),
        Some(Sub::Run(a)) => run::run(a, params),
        Some(Sub::Optimize(a)) => optimize::optimize(a),
        None => {
            let _ = Cli::command().write_long_help(&mut std::io::stderr());
            Err("a subcommand is needed".into())
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("myofmu: {e}");
            ExitCode::from(2)
        }
    }
}
