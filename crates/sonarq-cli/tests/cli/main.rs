//! The command line end to end (one test binary: every extra one is another link of rapier).

mod common;
mod convert;
mod generated;
mod goal;
mod learners;
mod live;
mod map;
mod robots;
mod schema;
mod train;
