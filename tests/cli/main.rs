//! End-to-end tests of the `harness` binary, one module per command: one
//! test binary, so that the workspace (Rerun included) is linked once.

mod check;
mod common;
mod docs;
mod faults;
mod gradients;
mod gws;
mod mjcf;
mod mutation;
mod outputs;
mod plan;
mod record;
mod reliability;
mod replay;
mod run;
mod sim;
mod sim_fixtures;
mod solve;
mod sweep;
