//! One module per subcommand: each has a clap `Args` struct and a `run` function.

pub mod automaton;
pub mod equiv;
pub mod execute;
pub mod fmt;
pub mod formula;
pub mod ground;
pub mod plan;
pub mod scene;
pub mod translate;
pub mod verify;
