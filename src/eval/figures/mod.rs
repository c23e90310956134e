//! The figures of a sweep, as PNG and SVG: curves per episode and greedy paths over the map.
pub use plan::{FigureNote, write_figures};

mod curves;
mod layout;
mod maps;
mod plan;
mod raster;
mod render;
