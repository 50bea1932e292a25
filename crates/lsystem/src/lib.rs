//! The cpfg L-system language (cpfg manual §2–5, thesis Ch. 2.1 and App. B): an in-process
//! C preprocessor, the parser, productions compiled to bytecode, and a fast derivation engine
//! that reproduces cpfg's strings, random numbers included.

pub mod diag;
pub mod preprocess;
pub mod source;
pub mod rng;
pub mod cfmt;
pub mod string;
pub mod syntax;
pub mod output;
