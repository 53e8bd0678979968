//! cosim: fixed-step co-simulation master (work in progress).
