//! Pictures: the `eta` plots of a run, the placement map of a plan, the
//! boundary of a grasp wrench space. Every one is drawn into memory and
//! written whole ([`grasp_io`]); text uses the bundled DejaVu Sans.

mod eta;
mod gws;
mod map;
mod png;

pub use eta::{curve_label, plot_spec, plotted_cases, write_plots, Curve, PanelSpec, PlotSpec, MAX_CURVES_PER_TASK};
pub use gws::write_boundary_plots;
pub use map::{task_units, viridis, write_map_png};
pub use png::{register_font, write_png};
