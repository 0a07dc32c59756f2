//! The simulated rig (to be written: issues 3 and 4).
