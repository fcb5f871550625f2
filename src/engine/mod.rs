//! The MPS crack engine: the method of PAPER.md, equation by equation.
#![forbid(unsafe_code)]
