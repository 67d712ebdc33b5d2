//! Argument parsing and exit codes. Every subcommand is a call into the library; errors are
//! printed as one line on stderr with exit status 2 (1 is reserved for "checked and found
//! different", e.g. `verify` and `check`).

use clap::{Args, Parser, Subcommand};
use glint::datapath::{quantize_unit, Config, Explain, Pipeline};
use glint::{Error, Result};

#[derive(Parser)]
#[command(name = "glint", version, about = "Bit-accurate cs_16 specular datapath: model, sweeps, golden vectors, RTL")]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Evaluate one sample: every stage's bits and value, and the f64 references.
    Eval(EvalArgs),
}

#[derive(Args)]
struct EvalArgs {
    /// A preset (q8, q12, q16, q24) or the path of a JSON config.
    #[arg(long, default_value = "q16")]
    config: String,
    /// The exponent, 16..=1024.
    #[arg(long)]
    n: u32,
    /// The dot product in [0, 1], rounded to the nearest input code (ties to even).
    #[arg(long, conflicts_with = "x_bits", required_unless_present = "x_bits")]
    x: Option<f64>,
    /// The raw input code (decimal or 0x hex), 0..=2^F_in.
    #[arg(long)]
    x_bits: Option<String>,
    /// N·L in [0, 1] for the modified models, rounded like --x.
    #[arg(long)]
    nl: Option<f64>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

fn parse_code(s: &str, what: &str) -> Result<u64> {
    let r = match s.strip_prefix("0x").or_else(|| s.strip_prefix("0X")) {
        Some(h) => u64::from_str_radix(h, 16),
        None => s.parse(),
    };
    r.map_err(|_| Error::Input(format!("{what} '{s}' is not an integer code (decimal or 0x hex)")))
}

fn eval(a: EvalArgs) -> Result<i32> {
    let cfg = Config::load(&a.config)?;
    let p = Pipeline::new(&cfg)?;
    if !(16..=1024).contains(&a.n) {
        return Err(Error::Input(format!("--n {} is out of range (allowed 16..=1024)", a.n)));
    }
    let x = match (a.x, &a.x_bits) {
        (Some(v), _) => quantize_unit(v, p.f_in, "--x")?,
        (None, Some(b)) => {
            let c = parse_code(b, "--x-bits")?;
            if c > 1u64 << p.f_in {
                return Err(Error::Input(format!(
                    "--x-bits {b} is out of range (allowed 0..={:#x} for UQ1.{})",
                    1u64 << p.f_in,
                    p.f_in
                )));
            }
            c
        }
        (None, None) => unreachable!("clap requires --x or --x-bits"),
    };
    let nl = match (a.nl, &p.nl) {
        (Some(v), Some(s)) => Some(quantize_unit(v, s.input_frac, "--nl")?),
        (Some(_), None) => {
            return Err(Error::Input(format!(
                "--nl is only for phong-modified and blinn-phong-modified (config {} is {})",
                cfg.name, cfg.model
            )))
        }
        (None, Some(_)) => {
            return Err(Error::Input(format!(
                "--nl is required for model {} (N·L in [0, 1])",
                cfg.model
            )))
        }
        (None, None) => None,
    };
    let e = Explain::new(&p, x, a.n, nl)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&e).expect("serializable"));
    } else {
        print!("{}", e.to_text());
    }
    Ok(0)
}

/// Run the command line; returns the exit status.
pub fn main() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            use clap::error::ErrorKind::*;
            if matches!(e.kind(), DisplayHelp | DisplayVersion | DisplayHelpOnMissingArgumentOrSubcommand) {
                let _ = e.print();
                return if e.kind() == DisplayHelpOnMissingArgumentOrSubcommand { 2 } else { 0 };
            }
            // One line: clap's first line, without its usage block.
            let text = e.render().to_string();
            let first = text.lines().next().unwrap_or("invalid arguments");
            eprintln!("glint: {}", first.trim_start_matches("error: "));
            return 2;
        }
    };
    let r = match cli.cmd {
        Cmd::Eval(a) => eval(a),
    };
    match r {
        Ok(code) => code,
        Err(e) => {
            eprintln!("glint: {e}");
            2
        }
    }
}
