//! Simulated GP-IB bus (to be written: issue 2).
