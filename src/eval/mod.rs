//! Evaluation sweeps over worlds x planners x seeds: parallel runs, shards and their merge,
//! the paper's tables, PNG and SVG figures, the sweep's Rerun recordings, and closed-loop
//! drives in worlds with movers, and the held-out benchmark (train on a world set, test on
//! sets never seen).
pub use curves::{Curves, MeanCurve};
pub use dynamic::{ASTAR_BLIND, ASTAR_REPLAN, succeeded};
pub use figures::{FigureNote, write_figures};
pub use held_out::{HeldOut, HeldOutRun, TestResult, check_set_sizes, held_out_markdown};
pub use merge::merge;
pub use recordings::{CURVES_RRD, RUN_RRD};
pub use results::{BaselineDrive, LearnerFlags, Results, RunKey, SweepHeader, WorldMap};
pub use shard::{Shard, ShardError};
pub use spread::Spread;
pub use sweep::{MAX_JOBS, MAX_SEEDS, Sweep, SweepOptions, parse_algos, write_outputs};
pub use tables::{AlgoSummary, tables_markdown};

mod curves;
mod dynamic;
mod figures;
mod held_out;
mod merge;
mod paper;
mod recordings;
mod results;
mod shard;
mod spread;
mod sweep;
mod tables;
