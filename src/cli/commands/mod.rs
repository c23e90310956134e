//! One file per subcommand: each runs its validated config and prints its text or JSON.
pub mod drive;
pub mod eval;
pub mod gen_world;
pub mod grid;
pub mod plan;
pub mod run;
pub mod train;
pub mod worlds;
