//! The command line: what the user typed (`args`), checked into configs (`config`), progress
//! and Ctrl-C (`progress`), and one file per subcommand (`commands`). Only this module and
//! `eval` see every part of the product; nothing imports `cli`.
pub use args::{
    Cli, Command, DriveArgs, DrivePlanner, EvalArgs, EvalCommand, EvalMergeArgs, GenArgs, GridArgs,
    LearnerArgs, PlanArgs, RunArgs, TrainArgs,
};

pub use config::navigator_config;

mod args;
mod commands;
mod config;
mod progress;

use std::io::Write;

use anyhow::{Context, Result, anyhow};
use clap::Parser;

/// Parses the command line and runs it.
pub fn run() -> Result<()> {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        // --help and --version print to stdout and exit 0.
        Err(e) if !e.use_stderr() => e.exit(),
        Err(e) => return Err(anyhow!(one_line(&e))),
    };
    progress::install_signal_handler();
    // No subcommand is the main job.
    let result = match cli.command.unwrap_or(Command::Run(cli.run)) {
        Command::Run(args) => commands::run::main_job(&args),
        Command::Grid(args) => commands::grid::grid(&args),
        Command::Worlds => commands::worlds::worlds(),
        Command::Drive(args) => commands::drive::drive(&args),
        Command::Train(args) => commands::train::train(&args),
        Command::Plan(args) => commands::plan::plan(&args),
        Command::Eval(args) => commands::eval::eval(&args),
        Command::Gen(args) => commands::gen_world::gen_world(&args),
    };
    // What stdout still buffers is written now, so that a full disk is an error, not lost.
    let flushed = std::io::stdout().flush().context("cannot write to stdout");
    result.and(flushed)
}

/// A clap usage error as one line: its first paragraph (a message, and what it lists on the
/// lines below, such as missing arguments) joined, without clap's `error: ` (the binary adds
/// its own prefix), pointing at `--help` for the usage clap would print below it.
fn one_line(error: &clap::Error) -> String {
    let rendered = error.render().to_string();
    let paragraph: Vec<&str> = rendered
        .lines()
        .take_while(|line| !line.trim().is_empty())
        .map(str::trim)
        .collect();
    let joined = if paragraph.is_empty() {
        "invalid arguments".to_string()
    } else {
        paragraph.join(" ")
    };
    let first = joined.strip_prefix("error: ").unwrap_or(&joined);
    format!("{first} (see --help)")
}
