//! The engine.

pub mod fire;
pub mod force;
pub mod guard;
pub mod integrate;
pub mod law;
pub mod neighbor;
pub mod parallel;
pub mod params;
pub mod rng;
pub mod scheme;
pub mod simd;
pub mod space;
pub mod stability;
pub mod state;
pub mod system;
