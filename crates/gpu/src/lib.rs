//! wmr's GPU code, the only crate that names wgpu: render passes that draw a frame plan and a
//! scene, and the Monte Carlo compute pass. The WGSL lives in the workspace's `shaders/`.
#![forbid(unsafe_code)]

pub mod render;
