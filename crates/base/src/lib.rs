//! wmr's leaves, below every layer: the one reader of files from outside ([`infile`]), the one
//! way a name reaches a terminal ([`shown`]), the located error of a TOML file ([`located`]),
//! fixed-point numbers ([`numfmt`]), markup escaping ([`markup`]) and the colour type
//! ([`color`]). It knows nothing of robots, pictures or commands.
#![forbid(unsafe_code)]

pub mod color;
pub mod infile;
pub mod located;
pub mod markup;
pub mod numfmt;
pub mod shown;
