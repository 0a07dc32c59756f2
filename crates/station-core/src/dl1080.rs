//! DL1080 driver over a GP-IB controller (to be written: issue 2).
