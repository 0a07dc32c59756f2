//! Bit-banged IEEE-488.1 controller (to be written: issue 2).
