//! Procedural textures in a leaf's texture space (thesis §6.2), evaluated by every
//! renderer backend at a shading point: `outline` (§6.2.1, the translucent rim of a
//! blade) and `parallel_veins` (§6.2.3, Algorithm 4). They know nothing of scenes or
//! shade trees: a backend passes the texture coordinates, the blade's width there and
//! the shading point's footprint in texture space, and gets a weight in [0, 1].
//!
//! Texture space is the generalized cylinder's (thesis Eq. 6.1–6.5): u runs across the
//! blade from one edge (0) to the other (1), v along it from the base (0) to the tip (1).

pub mod outline;
pub mod parallel_veins;

pub use outline::Outline;
pub use parallel_veins::{ParallelVeins, VeinError, VeinParams};
