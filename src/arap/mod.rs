//! Space-time as-rigid-as-possible editing (SPEC §6, paper §5.2–5.3).

pub mod rotation;
