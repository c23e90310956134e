//! Evaluation sweeps over worlds x planners x seeds: parallel runs, shards and their merge, the paper's tables, PNG and SVG figures and Rerun recordings.
pub use command::run_command;
pub use curves::{Curves, MeanCurve};
pub use figures::{FigureNote, write_figures};
pub use merge::merge;
pub use recordings::{CURVES_RRD, RUN_RRD};
pub use results::{LearnerFlags, Results, RunKey, SweepHeader, WorldMap, run_dir_name};
pub use shard::Shard;
pub use sweep::{Sweep, SweepOptions, parse_algos, write_outputs};
pub use tables::{AlgoSummary, Spread, tables_markdown};

mod command;
mod curves;
mod figures;
mod merge;
mod paper;
mod recordings;
mod results;
mod shard;
mod sweep;
mod tables;
