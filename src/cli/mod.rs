//! The command line: what the user typed (`args`), checked into configs (`config`), progress
//! and Ctrl-C (`progress`), and one file per subcommand (`commands`). Only this module and
//! `eval` see every part of the product; nothing imports `cli`.
pub use args::{
    Cli, Command, DriveArgs, DrivePlanner, EvalArgs, EvalCommand, EvalMergeArgs, GridArgs,
    LearnerArgs, PlanArgs, RunArgs, TrainArgs,
};

mod args;
mod commands;
mod config;
mod progress;

use std::io::Write;

use anyhow::{Context, Result};
use clap::Parser;

/// Parses the command line and runs it.
pub fn run() -> Result<()> {
    let cli = Cli::parse();
    // No subcommand is the main job.
    let result = match cli.command.unwrap_or(Command::Run(cli.run)) {
        Command::Run(args) => commands::run::main_job(&args),
        Command::Grid(args) => commands::grid::grid(&args),
        Command::Worlds => commands::worlds::worlds(),
        Command::Drive(args) => commands::drive::drive(&args),
        Command::Train(args) => commands::train::train(&args),
        Command::Plan(args) => commands::plan::plan(&args),
        Command::Eval(args) => commands::eval::eval(&args),
    };
    // What stdout still buffers is written now, so that a full disk is an error, not lost.
    let flushed = std::io::stdout().flush().context("cannot write to stdout");
    result.and(flushed)
}
