//! Shared fixtures of gepbot's criterion benchmarks (the benches live beside this file).
