//! The `wetgran` command. Every error is one line on stderr and a non-zero exit.

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;
use wetgran::io::checkpoint;
use wetgran::run::{RunOptions, RunOutcome, Runner};
use wetgran::scenario::Scenario;

#[derive(Parser)]
#[command(
    name = "wetgran",
    version,
    about = "Grain-resolved simulation of wet granular matter"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario into a run folder (summary.json, series.csv, checkpoints/).
    Run {
        scenario: PathBuf,
        #[command(flatten)]
        flags: RunFlags,
        /// Start from the grains and walls of a prepared packing (a checkpoint) instead of
        /// generating them; the scenario's phases then run on it.
        #[arg(long)]
        from: Option<PathBuf>,
        /// With --from: begin at this phase (the settings of the phases before it are applied
        /// without running them), e.g. `--start-phase shear` on a prepared packing.
        #[arg(long, requires = "from")]
        start_phase: Option<String>,
        /// Override a scenario value, e.g. `--set seed=2017 --set solver.tolerance=1e-4
        /// --set phases.shear.stop.axial_strain=0.02` (repeatable; checked like the file).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// Continue a run from a checkpoint.
    Resume {
        checkpoint: PathBuf,
        #[command(flatten)]
        flags: RunFlags,
    },
    /// Print a checkpoint's world digest (last line) after verifying it.
    Digest { file: PathBuf },
    /// Print a checkpoint's header.
    Info { file: PathBuf },
    /// One two-sphere liquid bridge, exact (Young–Laplace) and by Willett's formula, as JSON.
    Bridge(wetgran::cli::bridge::Args),
    /// Fit the Mohr–Coulomb envelope q_max = a σ3 + c over triaxial run folders.
    Envelope(wetgran::cli::envelope::Args),
    /// Delaunay pore network of a packing (CSV x,y,z,r or a checkpoint): VTU, cells.csv, summary.
    Network(wetgran::cli::network::Args),
    /// Plot q–ε_A and ε_V–ε_A of one or several triaxial run folders (PNG).
    Plot(wetgran::cli::plot::Args),
    /// List a run's instability events (CSV), with optional filters.
    Events(wetgran::cli::events::Args),
    /// Restore the state just before an event, verify its record bit for bit, write JSON + VTK.
    Replay(wetgran::cli::replay::Args),
    /// Morphogenesis of a liquid structure through its lineage (CSV or JSON).
    History(wetgran::cli::history::Args),
}

/// The flags `run` and `resume` share.
#[derive(clap::Args)]
struct RunFlags {
    #[arg(long)]
    out: PathBuf,
    /// Stop after this step even if phases remain.
    #[arg(long)]
    until_step: Option<u64>,
    /// No progress output.
    #[arg(long)]
    quiet: bool,
    /// Threads of the contact sweep (needs solver.order = "coloured"; same bits for any
    /// count).
    #[arg(long, default_value_t = 1)]
    threads: u32,
}

impl RunFlags {
    /// Sets the threads and runs `r` to the end or to `--until-step`; returns the step it
    /// started from and what the run did.
    fn drive(&self, r: &mut Runner) -> anyhow::Result<(u64, RunOutcome)> {
        r.set_threads(self.threads)?;
        let from = r.world.clock.step;
        let o = r.run(&RunOptions {
            until_step: self.until_step,
            progress: !self.quiet,
        })?;
        Ok((from, o))
    }
}

fn main() -> ExitCode {
    std::panic::set_hook(Box::new(|info| {
        eprintln!("wetgran: internal error (please report): {info}");
    }));
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if wetgran::cli::is_broken_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            // The cause chain on one line, without causes the message already quotes (an
            // error that prints "{path}: {source}" and also returns that source).
            let mut msg = e.to_string();
            for cause in e.chain().skip(1) {
                let c = cause.to_string();
                if !msg.contains(&c) {
                    msg.push_str(": ");
                    msg.push_str(&c);
                }
            }
            let msg = msg.replace('\n', " ");
            eprintln!("wetgran: error: {msg}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Run {
            scenario,
            flags,
            from,
            start_phase,
            set,
        } => {
            let sc = Scenario::load_with_overrides(&scenario, &set)?;
            let out = &flags.out;
            let mut r = match from {
                Some(ck) => Runner::from_packing(sc, &ck, out, start_phase.as_deref())?,
                None => Runner::new(sc, out)?,
            };
            let (from, o) = flags.drive(&mut r)?;
            wetgran::outln!(
                "{} steps to step {} ({}); digest {}; outputs in {}",
                o.final_step - from,
                o.final_step,
                if o.finished { "finished" } else { "stopped" },
                o.final_digest,
                out.display()
            );
        }
        Command::Resume { checkpoint, flags } => {
            let out = &flags.out;
            let mut r = Runner::resume(&checkpoint, out)?;
            let (from, o) = flags.drive(&mut r)?;
            wetgran::outln!(
                "resumed at step {from}, now at step {} ({}); digest {}; outputs in {}",
                o.final_step,
                if o.finished { "finished" } else { "stopped" },
                o.final_digest,
                out.display()
            );
        }
        Command::Digest { file } => {
            let ck = checkpoint::load(&file)?;
            for (name, d) in &ck.header.sections {
                wetgran::outln!("{name} {d}");
            }
            wetgran::outln!("{}", ck.header.world_digest);
        }
        Command::Info { file } => {
            let h = checkpoint::read_header(&file)?;
            wetgran::outln!("{}", serde_json::to_string_pretty(&h)?);
        }
        Command::Bridge(args) => wetgran::cli::bridge::run(&args)?,
        Command::Envelope(args) => wetgran::cli::envelope::run(&args)?,
        Command::Plot(args) => wetgran::cli::plot::run(&args)?,
        Command::Network(args) => wetgran::cli::network::run(&args)?,
        Command::Events(args) => wetgran::cli::events::run(&args)?,
        Command::Replay(args) => wetgran::cli::replay::run(&args)?,
        Command::History(args) => wetgran::cli::history::run(&args)?,
    }
    Ok(())
}
