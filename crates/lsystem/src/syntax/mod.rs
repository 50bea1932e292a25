//! Reading L-system text: the lexer, the syntax tree and the parser.

pub mod ast;
pub mod lexer;
pub mod parser;

pub use parser::{ParsedFile, SyntaxIssue, parse};
