//! sonarq-map's integration tests, one binary.

mod common;
mod config;
mod figure;
mod metrics;
mod odometry;
mod properties;
mod ros_writer;
mod sensor_model;
